#include "wvs/parallel/runs.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

BOOST_AUTO_TEST_SUITE(runs_test)

namespace {

// A result that depends on its index alone, with bits a decimal round trip would lose.
double value_of(int i) { return std::sqrt(2.0 + i) / 3.0 + 1e-300 * i; }

std::vector<double> run_values(int count, int threads) {
  wvs::IndexedRunOptions options;
  options.threads = threads;
  return wvs::run_indexed<double>(
      count, options, [](int i) { return value_of(i); }, [](const double& x, wvs::ByteWriter& w) { w.put(x); },
      [](wvs::ByteReader& r) { return r.get<double>(); });
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

}  // namespace

BOOST_AUTO_TEST_CASE(results_come_in_index_order_whatever_the_number_of_threads) {
  const std::vector<double> one = run_values(37, 1);
  BOOST_REQUIRE_EQUAL(one.size(), 37u);
  for (int i = 0; i < 37; ++i) BOOST_TEST(same_bits(one[i], value_of(i)), "index " << i);
  for (int threads : {2, 5, 64}) {
    const std::vector<double> many = run_values(37, threads);
    BOOST_REQUIRE_EQUAL(many.size(), one.size());
    for (int i = 0; i < 37; ++i) BOOST_TEST(same_bits(many[i], one[i]), threads << " threads, index " << i);
  }
}

BOOST_AUTO_TEST_CASE(a_failing_index_is_reported_and_the_others_still_run) {
  wvs::IndexedRunOptions options;
  options.threads = 3;
  const auto results = wvs::run_indexed(10, options, [](int i) -> std::string {
    if (i == 4 || i == 7) throw std::runtime_error("index " + std::to_string(i) + " failed");
    return std::string(static_cast<std::size_t>(i), 'x');
  });
  BOOST_REQUIRE_EQUAL(results.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    const bool fails = i == 4 || i == 7;
    BOOST_TEST(results[i].ok() == !fails, "index " << i);
    if (!fails) BOOST_TEST(results[i].bytes == std::string(static_cast<std::size_t>(i), 'x'));
  }
  BOOST_TEST(results[4].error == "index 4 failed");
}

BOOST_AUTO_TEST_CASE(the_typed_form_throws_the_lowest_failing_index) {
  wvs::IndexedRunOptions options;
  options.threads = 4;
  try {
    wvs::run_indexed<int>(
        20, options,
        [](int i) {
          if (i % 6 == 5) throw std::runtime_error("bad " + std::to_string(i));
          return i;
        },
        [](const int& x, wvs::ByteWriter& w) { w.put(x); }, [](wvs::ByteReader& r) { return r.get<int>(); },
        "sample");
    BOOST_FAIL("expected wvs::InvalidInput");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "sample");
    BOOST_TEST(std::string(e.what()).find("sample 5: bad 5") != std::string::npos, e.what());
  }
}

BOOST_AUTO_TEST_CASE(the_archive_keeps_every_bit) {
  const double values[] = {-0.0, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(), 0.1 + 0.2};
  wvs::ByteWriter writer;
  for (double x : values) writer.put(x);
  writer.put(std::string_view("text with\0a zero", 16));
  writer.put(-7);
  const std::string bytes = writer.take();
  wvs::ByteReader reader(bytes);
  for (double x : values) BOOST_TEST(same_bits(reader.get<double>(), x));
  BOOST_TEST(reader.get_string() == std::string("text with\0a zero", 16));
  BOOST_TEST(reader.get<int>() == -7);
  BOOST_TEST(reader.at_end());
  BOOST_CHECK_THROW(reader.get<std::uint8_t>(), wvs::InvalidInput);  // nothing left
  wvs::ByteReader cut(std::string_view(bytes).substr(0, bytes.size() - 3));
  for (std::size_t k = 0; k < std::size(values); ++k) cut.get<double>();
  cut.get_string();
  BOOST_CHECK_THROW(cut.get<int>(), wvs::InvalidInput);  // 3 of its 4 bytes missing
}

BOOST_AUTO_TEST_CASE(bad_counts_are_refused_by_name) {
  wvs::IndexedRunOptions options;
  const auto nothing = [](int) { return std::string(); };
  BOOST_TEST(wvs::run_indexed(0, options, nothing).empty());
  try {
    wvs::run_indexed(-1, options, nothing);
    BOOST_FAIL("expected wvs::InvalidInput");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "count");
  }
  options.threads = -2;
  try {
    wvs::run_indexed(3, options, nothing);
    BOOST_FAIL("expected wvs::InvalidInput");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "threads");
  }
}

BOOST_AUTO_TEST_CASE(one_process_without_a_launcher) {
  BOOST_TEST(wvs::Processes::count() == 1);
  BOOST_TEST(wvs::Processes::rank() == 0);
  BOOST_TEST(wvs::Processes::is_root());
}

BOOST_AUTO_TEST_SUITE_END()  // runs_test
