// Tests of core/include/wvs/check.hpp's number formatter: detail::to_text, the one formatter of
// every message, writes the shortest text that reads back as the same double.
#include "wvs/check.hpp"

#include <boost/test/unit_test.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

BOOST_AUTO_TEST_SUITE(check_test)

namespace {

double read_back(const std::string& text) {
  double x = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  BOOST_REQUIRE_MESSAGE(ec == std::errc() && end == text.data() + text.size(), "cannot read back '" << text << "'");
  return x;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

BOOST_AUTO_TEST_CASE(to_text_writes_the_numbers_of_the_messages_as_a_user_typed_them) {
  using wvs::detail::to_text;
  BOOST_TEST(to_text(-1.0) == "-1");  // std::to_string: "-1.000000"
  BOOST_TEST(to_text(0.7) == "0.7");  // %.17g: "0.69999999999999996"
  BOOST_TEST(to_text(1e-7) == "1e-07");  // std::to_string: "0.000000"
  BOOST_TEST(to_text(4294967295.0) == "4294967295");
  BOOST_TEST(to_text(std::numeric_limits<double>::quiet_NaN()) == "nan");
  BOOST_TEST(to_text(std::numeric_limits<double>::infinity()) == "inf");
  BOOST_TEST(to_text(-std::numeric_limits<double>::infinity()) == "-inf");
  BOOST_TEST(to_text(-std::numeric_limits<double>::denorm_min()) == "-5e-324");
  // Negative control: 17 significant digits, what to_text wrote before, is not the shortest.
  BOOST_TEST(wvs::detail::format_number(0.7, 17) == "0.69999999999999996");
}

BOOST_AUTO_TEST_CASE(to_text_reads_back_bit_for_bit_and_is_never_longer_than_17_digits_would_be) {
  std::mt19937_64 rng(22);
  for (int k = 0; k < 10000; ++k) {
    double x = 0.0;
    const std::uint64_t bits = rng();
    std::memcpy(&x, &bits, sizeof x);
    if (!std::isfinite(x)) continue;
    const std::string text = wvs::detail::to_text(x);
    BOOST_TEST_REQUIRE(same_bits(read_back(text), x), text);
    BOOST_TEST_REQUIRE(text.size() <= wvs::detail::format_number(x, 17, wvs::detail::NumberStyle::kScientific).size(), text);
  }
}

BOOST_AUTO_TEST_CASE(format_number_has_room_for_the_longest_fixed_form) {
  // 309 integer digits, the point and 17 decimals: the buffer once held 350 characters and fell
  // back to std::to_string beyond.
  const std::string text = wvs::detail::format_number(-std::numeric_limits<double>::max(), 17, wvs::detail::NumberStyle::kFixed);
  BOOST_TEST(text.size() == 1 + 309 + 1 + 17);
  BOOST_TEST(same_bits(read_back(text), -std::numeric_limits<double>::max()));
}

BOOST_AUTO_TEST_SUITE_END()  // check_test
