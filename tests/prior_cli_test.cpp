// `trusmesh prior build|info` and `trusmesh fit --prior` (issue 11): the
// shipped model is rebuilt byte for byte from the real glands (skipped where
// ../shared/data is absent), bad model files exit 2 naming the file, and the
// fit report names the prior used.
#include "support/cli_run.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace trusmesh::testing;

class PriorCli : public CliTest {};

TEST_F(PriorCli, BuildReproducesTheShippedModelByteForByte) {
  const fs::path dir = fs::path(TRUSMESH_SHARED_DATA_DIR) / "msd-prostate-labels";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "real data not found at " << dir << " (../shared/data is absent): skipped";
  std::vector<std::string> args = {"prior", "build"};
  std::vector<std::string> labels;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("prostate_", 0) == 0) labels.push_back(e.path().string());
  std::sort(labels.begin(), labels.end());
  ASSERT_EQ(labels.size(), 16u);
  args.insert(args.end(), labels.begin(), labels.end());
  args.push_back("-o");
  args.push_back(path("model.json"));
  const CliResult r = run_args(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(path("model.json")), slurp(repo_file("data/models/prostate-msd16.json")))
      << "data/models/prostate-msd16.json is not what `trusmesh prior build` makes from the 16 glands";
}

TEST_F(PriorCli, InfoPrintsTheModesAndTheLicence) {
  const CliResult r = run_args({"prior", "info", repo_file("data/models/prostate-msd16.json")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("10 modes from 16 training shapes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("CC-BY-SA-4.0"), std::string::npos) << r.out;
  const CliResult j = run_args({"prior", "info", "--json", repo_file("data/models/prostate-msd16.json")});
  ASSERT_EQ(j.code, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  ASSERT_EQ(doc["variance_fraction"].size(), 10u);
  double prev = 1;
  for (const auto& f : doc["variance_fraction"]) {
    EXPECT_LE(f.get<double>(), prev) << "modes are sorted by variance";
    prev = f.get<double>();
  }
}

TEST_F(PriorCli, BadModelFilesExitTwoNamingTheFile) {
  {
    std::ofstream(path("bad.json")) << "{\"format\": \"trusmesh.shape-model\", \"version\": 1, \"resolution\": 8}";
  }
  expect_bad_input(run_args({"prior", "info", path("bad.json")}), path("bad.json"));
  {
    std::ofstream(path("notjson.json")) << "this is not JSON";
  }
  expect_bad_input(run_args({"prior", "info", path("notjson.json")}), path("notjson.json"));
  expect_bad_input(run_args({"prior", "info", path("missing.json")}), path("missing.json"));
  // fit --prior with a bad model: exit 2, nothing written.
  const CliResult f = run_args({"fit", repo_file("data/synthetic/demo-session.json"), "-o", path("out.stl"), "--prior", path("bad.json")});
  expect_bad_input(f, path("bad.json"));
  EXPECT_FALSE(fs::exists(path("out.stl")));
  // Too few label maps to build a model.
  expect_bad_input(run_args({"prior", "build", repo_file("data/synthetic/demo-session.json"), "-o", path("m.json")}),
                   "demo-session.json");
}

TEST_F(PriorCli, FitReportNamesThePriorUsed) {
  const CliResult with = run_args({"fit", repo_file("data/synthetic/demo-session.json"), "-o", path("a.stl"), "--prior",
                                   "shipped", "--report", path("a.json")});
  ASSERT_EQ(with.code, 0) << with.err;
  const auto a = nlohmann::json::parse(slurp(path("a.json")));
  EXPECT_EQ(a["prior"]["model"], "prostate-msd16 (shipped)");
  EXPECT_TRUE(a["prior"]["used"].get<bool>());
  EXPECT_EQ(a["prior"]["mode_sd"].size(), 10u);
  const CliResult without = run_args({"fit", repo_file("data/synthetic/demo-session.json"), "-o", path("b.stl"), "--prior",
                                      "none", "--report", path("b.json")});
  ASSERT_EQ(without.code, 0) << without.err;
  const auto b = nlohmann::json::parse(slurp(path("b.json")));
  EXPECT_FALSE(b["prior"]["used"].get<bool>());
  EXPECT_EQ(b["prior"]["mode_sd"].size(), 0u);
}
