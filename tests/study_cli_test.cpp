// `trusmesh study` on a tiny grid (one scheme, two counts, one seed, the
// three methods): it writes study.csv (one row per case and method, scores
// that make sense), study.md and study.png (a real, non-empty PNG drawn by
// gnuplot), and reports progress on stderr. A noise study (--noise-kind,
// a list of --noise sigmas, --uncertainty) has one row per noise kind x sigma
// x fit, vspring once per uncertainty, and tables and a plot against sigma.
// The repeatability mode writes its pairwise table. Bad options exit 2.
#include "support/cli_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using trusmesh::testing::CliResult;
using trusmesh::testing::repo_file;
using trusmesh::testing::sh_quote;
using trusmesh::testing::slurp;

namespace {

class StudyCli : public trusmesh::testing::CliTest {};

std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!line.empty() && line.back() == sep) out.push_back("");
  return out;
}

/// The CSV as maps column -> value (no quoted commas in these files' first columns).
std::vector<std::map<std::string, std::string>> read_csv(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (size_t c = 0; c < header.size() && c < cells.size(); ++c) row[header[c]] = cells[c];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_F(StudyCli, TinyGridWritesCsvMarkdownAndPlot) {
  const std::string truth = repo_file("data/synthetic/demo-truth.stl");
  const std::string out = path("study");
  const CliResult r = run("study --truth " + sh_quote(truth) +
                          " --schemes 2 --counts 8,16 --seeds 1 --methods vspring,laplacian,rbf --threads 2 -o " +
                          sh_quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  // Progress on stderr: the truth, then cases done of total, ending at 6/6.
  EXPECT_NE(r.err.find("study: truth demo-truth"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("6/6 cases (100 %)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ETA"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("study: 6 cases (6 ok, 0 n/a, 0 failed)"), std::string::npos) << r.out;

  const auto rows = read_csv(slurp(fs::path(out) / "study.csv"));
  ASSERT_EQ(rows.size(), 6u);  // 1 scheme x 2 counts x 1 seed x 3 methods
  std::map<std::string, int> methods;
  for (const auto& row : rows) {
    SCOPED_TRACE(row.at("method") + " " + row.at("count"));
    methods[row.at("method")]++;
    EXPECT_EQ(row.at("truth"), "demo-truth");
    EXPECT_EQ(row.at("scheme"), "2");
    EXPECT_EQ(row.at("status"), "ok");
    EXPECT_EQ(row.at("contours"), row.at("count"));
    const double mean = std::stod(row.at("mean_mm")), haus = std::stod(row.at("hausdorff_mm"));
    EXPECT_GT(mean, 0.0);
    EXPECT_LT(mean, 2.0);  // full oblique loops of a 25 mL gland: well under 2 mm for any method
    EXPECT_GE(haus, mean);
    EXPECT_LE(std::stod(row.at("p50_mm")), std::stod(row.at("p95_mm")));
    EXPECT_EQ(row.at("watertight"), "1");
    EXPECT_GT(std::stod(row.at("volume_truth_ml")), 10.0);
  }
  EXPECT_EQ(methods["vspring"], 2);
  EXPECT_EQ(methods["laplacian"], 2);
  EXPECT_EQ(methods["rbf"], 2);

  const std::string md = slurp(fs::path(out) / "study.md");
  EXPECT_NE(md.find("# trusmesh study"), std::string::npos);
  EXPECT_NE(md.find("| "), std::string::npos) << "no table in study.md";
  EXPECT_NE(md.find("vspring"), std::string::npos);
  EXPECT_NE(md.find("rbf"), std::string::npos);

  const fs::path png = fs::path(out) / "study.png";
  ASSERT_TRUE(fs::exists(png)) << "study.png missing (is gnuplot installed? scripts/deps.sh installs gnuplot-nox)\n" << r.err;
  const std::string bytes = slurp(png);
  EXPECT_GT(bytes.size(), 2000u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_NE(bytes.find("IEND"), std::string::npos);
  // The data and script that redraw the plot are kept; no temporary is left.
  EXPECT_TRUE(fs::exists(fs::path(out) / "study_plot.dat"));
  EXPECT_TRUE(fs::exists(fs::path(out) / "study_plot.gp"));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_NE(e.path().filename().string()[0], '.') << "left behind: " << e.path();
}

TEST_F(StudyCli, PartialContoursMakeRbfNotApplicable) {
  const std::string out = path("study");
  const CliResult r = run("study --truth " + sh_quote(repo_file("data/synthetic/demo-truth.stl")) +
                          " --schemes 3 --counts 10 --seeds 1 --methods vspring,rbf --threads 1 -o " + sh_quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv(slurp(fs::path(out) / "study.csv"));
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) EXPECT_EQ(row.at("status"), row.at("method") == "rbf" ? "n/a" : "ok") << row.at("method");
}

TEST_F(StudyCli, NoiseStudyHasARowPerNoiseKindSigmaAndFit) {
  const std::string out = path("noise");
  const CliResult r = run("study --truth " + sh_quote(repo_file("data/synthetic/demo-truth.stl")) +
                          " --schemes 3 --noise-kind white,hand --noise 0,1 --uncertainty 0,1 --counts 10 --seeds 1"
                          " --threads 2 -o " + sh_quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  // 2 kinds x 2 sigmas x (vspring at 2 uncertainties + laplacian + rbf) = 16 rows; rbf n/a (partial contours).
  EXPECT_NE(r.out.find("study: 16 cases (12 ok, 4 n/a, 0 failed)"), std::string::npos) << r.out;
  const std::string csv = slurp(fs::path(out) / "study.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  const size_t columns = split(header).size();
  EXPECT_NE(header.find(",noise_mm,noise_kind,uncertainty_mm,"), std::string::npos) << header;
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.size(), 16u);
  {
    std::istringstream in(csv);
    std::string line;
    while (std::getline(in, line)) EXPECT_EQ(split(line).size(), columns) << line;
  }
  std::map<std::string, int> fits;  // method / uncertainty -> rows
  std::map<std::string, std::string> exact_mean;  // kind -> vspring exact mean at sigma 0
  for (const auto& row : rows) {
    SCOPED_TRACE(row.at("method") + " " + row.at("noise_kind") + " " + row.at("noise_mm") + " " + row.at("uncertainty_mm"));
    EXPECT_TRUE(row.at("noise_kind") == "white" || row.at("noise_kind") == "hand");
    EXPECT_TRUE(row.at("noise_mm") == "0.000" || row.at("noise_mm") == "1.000");
    EXPECT_EQ(row.at("count"), "10");
    fits[row.at("method") + "/" + row.at("uncertainty_mm")]++;
    if (row.at("method") == "vspring") {
      EXPECT_TRUE(row.at("uncertainty_mm") == "0.000" || row.at("uncertainty_mm") == "1.000");
    } else {
      EXPECT_EQ(row.at("uncertainty_mm"), "");  // laplacian and rbf take no uncertainty
    }
    EXPECT_EQ(row.at("status"), row.at("method") == "rbf" ? "n/a" : "ok");
    if (row.at("method") == "vspring" && row.at("uncertainty_mm") == "0.000" && row.at("noise_mm") == "0.000")
      exact_mean[row.at("noise_kind")] = row.at("mean_mm");
  }
  EXPECT_EQ(fits["vspring/0.000"], 4);
  EXPECT_EQ(fits["vspring/1.000"], 4);
  EXPECT_EQ(fits["laplacian/"], 4);
  EXPECT_EQ(fits["rbf/"], 4);
  // Without noise the kinds are the same contours.
  ASSERT_EQ(exact_mean.size(), 2u);
  EXPECT_EQ(exact_mean["white"], exact_mean["hand"]);

  // The tables pivot on the noise: rows kind x sigma, columns the fits.
  const std::string md = slurp(fs::path(out) / "study.md");
  EXPECT_NE(md.find("## Noise"), std::string::npos) << md;
  EXPECT_NE(md.find("| noise | σ (mm) | vspring σ=1 | vspring exact | laplacian | rbf |"), std::string::npos) << md;
  EXPECT_NE(md.find("| hand | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("--noise 0,1 --noise-kind white,hand --uncertainty 0,1"), std::string::npos) << md;
  // The plot is against sigma: one series per fit x kind.
  const std::string dat = slurp(fs::path(out) / "study_plot.dat");
  EXPECT_NE(dat.find("# noise_mm mean_mm"), std::string::npos) << dat;
  EXPECT_NE(dat.find("# vspring σ=1, hand"), std::string::npos) << dat;
  EXPECT_NE(slurp(fs::path(out) / "study_plot.gp").find("noise σ (mm)"), std::string::npos);
  EXPECT_TRUE(fs::exists(fs::path(out) / "study.png")) << r.err;
}

TEST_F(StudyCli, RepeatabilityComparesEveryOrderedPairOfUsers) {
  const std::string out = path("repeat");
  const CliResult r = run("study --truth " + sh_quote(repo_file("data/synthetic/demo-truth.stl")) +
                          " --repeat-users 4 --counts 16 --methods vspring --threads 2 -o " + sh_quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("repeatability"), std::string::npos) << r.err;
  const auto rows = read_csv(slurp(fs::path(out) / "repeatability.csv"));
  ASSERT_EQ(rows.size(), 12u);  // 4 users: 12 ordered pairs (the seed's Table 1)
  EXPECT_TRUE(fs::exists(fs::path(out) / "repeatability.md"));
  EXPECT_NE(slurp(fs::path(out) / "repeatability.md").find("Dice"), std::string::npos);
}

TEST_F(StudyCli, BadOptionsExitTwo) {
  const std::string truth = sh_quote(repo_file("data/synthetic/demo-truth.stl"));
  for (const std::string bad : {"--schemes 4", "--counts 1", "--counts 5:3", "--methods vspring,magic", "--noise -1"}) {
    const CliResult r = run("study --truth " + truth + " " + bad + " -o " + sh_quote(path("x")));
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << bad << "\n" << r.err;
  }
  // The noise axes: the message names the option.
  for (const std::string bad : {"--noise-kind white,pink", "--noise 0,0.5..1", "--noise 0,,1", "--noise-corr 0",
                                "--uncertainty 0,-1", "--uncertainty x", "--repeat-users 3 --noise 0,1",
                                "--repeat-users 3 --noise-kind white,hand", "--repeat-users 3 --uncertainty 0,1"}) {
    const CliResult r = run("study --truth " + truth + " " + bad + " -o " + sh_quote(path("x")));
    const std::string option = bad.substr(bad.rfind("--"), bad.find(' ', bad.rfind("--")) - bad.rfind("--"));
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("error: " + option + ": ", 0), 0u) << bad << "\n" << r.err;
  }
  const CliResult missing = run("study --truth " + sh_quote(path("missing.stl")) + " -o " + sh_quote(path("x")));
  trusmesh::testing::expect_bad_input(missing, path("missing.stl"));
}
