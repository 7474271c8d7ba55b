// The simulator with a vision section (simulator.cpp's measurement hook): the law reads the
// trackers, never a lost dot; runs are reproducible; without the section the measurement is the
// analytic projection, bit for bit.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "wvs/io/scenario_yaml.hpp"
#include "wvs/simulation/simulator.hpp"

namespace wvs {
BOOST_AUTO_TEST_SUITE(rendered_simulation_test)
namespace {

namespace fs = std::filesystem;

Scenario shipped(const std::string& name, double duration) {
  Scenario s = load_scenario(fs::path(WVS_SOURCE_DIR) / "scenarios" / (name + ".yaml"));
  s.duration = duration;
  return s;
}

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("wvs-rendered-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

// The CSV as rows of numbers (nan kept), with its header.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return static_cast<int>(k);
    BOOST_FAIL("no column " + name);
    return -1;
  }
};

Csv read_csv(const fs::path& file) {
  Csv csv;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::stringstream names(line);
  for (std::string word; std::getline(names, word, ',');) csv.header.push_back(word);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(cell == "nan" ? std::nan("") : std::stod(cell));
    csv.rows.push_back(row);
  }
  return csv;
}

BOOST_AUTO_TEST_CASE(the_law_never_reads_a_lost_dot_and_a_dot_leaving_is_cut_then_lost) {
  // paper-zoom-rendered to t = 4.5 s: P8 is pushed out of the zooming image at about 3.5 s.
  const Scenario s = shipped("paper-zoom-rendered", 4.5);
  SimulationOptions options;
  options.csv_file = scratch("weighted-ibvs.csv");
  const LawRun run = simulate_law(s, LawKind::kWeightedImageBased, options);
  BOOST_REQUIRE(run.completed);
  BOOST_REQUIRE(run.vision.has_value());
  BOOST_TEST(run.vision->frames == run.steps);
  BOOST_TEST(run.vision->lost_events >= 1);
  const Csv csv = read_csv(options.csv_file);
  const int n = static_cast<int>(s.object_points.cols());
  bool cut_before_lost = false;
  for (int i = 0; i < n; ++i) {
    const std::string k = std::to_string(i + 1);
    const int status = csv.column("status" + k), u = csv.column("u" + k), w = csv.column("w" + k);
    bool was_cut = false;
    for (const std::vector<double>& row : csv.rows) {
      const int code = static_cast<int>(row[static_cast<std::size_t>(status)]);
      if (code == static_cast<int>(TrackStatus::kCut)) was_cut = true;
      if (code == static_cast<int>(TrackStatus::kLost)) {
        // Not measured: no pixel for the law, no weight.
        BOOST_TEST(std::isnan(row[static_cast<std::size_t>(u)]));
        BOOST_TEST(row[static_cast<std::size_t>(w)] == 0.0);
        if (was_cut) cut_before_lost = true;
      } else {
        BOOST_TEST(std::isfinite(row[static_cast<std::size_t>(u)]));
      }
    }
  }
  BOOST_TEST(cut_before_lost);
  // The law's count of measured points is the trackers' (the lost ones out).
  const int measured = csv.column("measured");
  for (const std::vector<double>& row : csv.rows) {
    int live = 0;
    for (int i = 0; i < n; ++i)
      live += static_cast<int>(row[static_cast<std::size_t>(csv.column("status" + std::to_string(i + 1)))]) !=
              static_cast<int>(TrackStatus::kLost);
    BOOST_TEST(row[static_cast<std::size_t>(measured)] == live);
  }
}

BOOST_AUTO_TEST_CASE(identical_rendered_runs_give_identical_csvs_and_another_noise_seed_does_not) {
  Scenario s = shipped("paper-robot-constant-L-rendered", 1.0);
  const auto csv_of = [&](const Scenario& scenario, const std::string& name) {
    SimulationOptions options;
    options.csv_file = scratch(name);
    simulate_law(scenario, LawKind::kWeightedInvariant, options);
    return read_file(options.csv_file);
  };
  BOOST_REQUIRE(s.vision->image_noise > 0.0);
  const std::string first = csv_of(s, "a.csv");
  const std::string second = csv_of(s, "b.csv");
  BOOST_TEST(first.size() > 1000u);
  BOOST_TEST((first == second));
  // Negative control: the noise's seed shows in the tracked pixels.
  s.vision->seed = 2;
  BOOST_TEST((csv_of(s, "c.csv") != first));
}

BOOST_AUTO_TEST_CASE(without_a_vision_section_the_law_reads_the_analytic_projection_bit_for_bit) {
  // paper-zoom to 4.5 s, P8 leaving included; the rendered twin must differ (the negative control).
  for (const std::string name : {"paper-zoom", "paper-zoom-rendered"}) {
    const Scenario s = shipped(name, 4.5);
    double largest = 0.0;
    long mismatched_visibility = 0;
    SimulationOptions options;
    options.observer = [&](const StepView& view) {
      for (int i = 0; i < view.c_points.cols(); ++i) {
        const Eigen::Vector3d c_P = view.c_points.col(i);
        const bool sees = view.camera.sees(c_P);
        if (sees != static_cast<bool>(view.measurement.measured(i))) ++mismatched_visibility;
        if (sees && view.measurement.measured(i))
          largest = std::max(largest, (view.measurement.pixels.col(i) - view.camera.project(c_P)).cwiseAbs().maxCoeff());
      }
    };
    simulate_law(s, LawKind::kWeightedImageBased, options);
    BOOST_TEST_MESSAGE(name << ": largest |measured - projected| " << largest << " px, " << mismatched_visibility
                            << " visibility mismatches");
    if (!s.vision) {
      BOOST_TEST(largest == 0.0);  // exactly: the same expression, not a tolerance
      BOOST_TEST(mismatched_visibility == 0);
    } else {
      BOOST_TEST(largest > 0.01);
    }
  }
}

BOOST_AUTO_TEST_CASE(with_a_robot_the_images_are_rendered_at_the_camera_rate) {
  const Scenario s = shipped("paper-robot-constant-L-rendered", 1.0);
  const LawRun run = simulate_law(s, LawKind::kWeightedImageBased);
  BOOST_REQUIRE(run.vision.has_value());
  // 25 Hz over [0, 1] s: images at t = 0, 0.04, ..., 1.0.
  BOOST_TEST(run.vision->frames == 26);
  BOOST_TEST(run.steps == 101);
}

}  // namespace

BOOST_AUTO_TEST_SUITE_END()  // rendered_simulation_test
}  // namespace wvs
