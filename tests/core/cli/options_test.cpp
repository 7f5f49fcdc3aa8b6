// Stage options that check themselves (semloc/options.hpp): binding to CLI11
// (plain decimals only, defaults, required), the provenance a struct records,
// and check() as a usage error of StageCli::run.
#include "semloc/options.hpp"

#include <gtest/gtest.h>

#include "semloc/error.hpp"
#include "semloc/stage_options.hpp"

using namespace semloc;

namespace {

struct Toy {
  std::string name = "x";
  int count = 3;
  std::uint32_t small = 7;
  std::uint64_t big = 1;
  std::optional<std::uint64_t> seed;
  double rate = 0.5;
  bool fast = false;
  std::vector<std::string> params;
  template <class F>
  void fields(F&& f) {
    f(name, Opt("--name", "a name").showDefault().record("name"));
    f(count, Opt("--count", "a count").positive().showDefault().record("count"));
    f(small, Opt("--small", "a small number").showDefault());
    f(big, Opt("--big", "a big number").nonNegative().record("big"));
    f(seed, Opt("--seed", "a seed").record("seed"));
    f(rate, Opt("--rate", "a rate").check(StageCli::finiteNonNegative()).record("rate"));
    f(fast, Opt("--fast", "go fast").record("fast"));
    f(params, Opt("--param", "KEY=VALUE").typeName("KEY=VALUE").takeAll());
  }
  void check() const {
    if (count == 2 && fast) throw Error("--count 2 cannot go --fast");
  }
};

/// Parses args into a fresh Toy; "" when accepted, else CLI11's message.
std::string parse(Toy& t, std::vector<std::string> args) {
  CLI::App app("toy");
  bindOptions(app, t);
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Options, EveryIntegerFieldIsAPlainDecimal) {
  for (const std::string flag : {"--count", "--small", "--big", "--seed"}) {
    for (const std::string bad : {"050", "0x10", "1e3", "+-1", "", "12345678901234567890123"}) {
      Toy t;
      EXPECT_NE(parse(t, {flag, bad}), "") << flag << " " << bad << " must be refused";
    }
    Toy t;
    EXPECT_EQ(parse(t, {flag, "50"}), "") << flag;
  }
  Toy t;
  EXPECT_NE(parse(t, {"--count", "050"}).find("leading zero"), std::string::npos) << "not read as octal 40";
  EXPECT_NE(parse(t, {"--count", "0"}).find("at least 1"), std::string::npos);
  EXPECT_NE(parse(t, {"--big", "-1"}).find("negative"), std::string::npos);
  EXPECT_NE(parse(t, {"--rate", "nan"}), "");
}

TEST(Options, ValuesAndDefaults) {
  Toy t;
  ASSERT_EQ(parse(t, {"--count", "12", "--seed", "9", "--fast", "--param", "a=1", "b=2"}), "");
  EXPECT_EQ(t.count, 12);
  EXPECT_EQ(t.seed, std::optional<std::uint64_t>(9));
  EXPECT_TRUE(t.fast);
  EXPECT_EQ(t.params, (std::vector<std::string>{"a=1", "b=2"}));
  EXPECT_EQ(t.name, "x");
  EXPECT_EQ(t.small, 7u);

  Toy d;
  CLI::App app("toy");
  bindOptions(app, d);
  std::vector<std::string> none;
  app.parse(none);
  EXPECT_EQ(app.get_option("--name")->get_default_str(), "x");
  EXPECT_EQ(app.get_option("--count")->get_default_str(), "3");
  EXPECT_EQ(app.get_option("--big")->get_default_str(), "") << "no showDefault: the echo says (unset)";
  EXPECT_FALSE(d.seed.has_value());
}

TEST(Options, RecordsTypedValuesAndLeavesUnsetOptionalsOut) {
  Toy t;
  EXPECT_EQ(recordedOptions(t).dump(), R"({"big":1,"count":3,"fast":false,"name":"x","rate":0.5})");
  t.seed = 42;
  EXPECT_EQ(recordedOptions(t).at("seed"), 42u);
  EXPECT_TRUE(recordedOptions(t).at("seed").is_number_unsigned());
  EXPECT_TRUE(recordedOptions(t).at("count").is_number_integer());

  const Provenance p = stageProvenance("toy", t, {{"plugin_params", {{"radius", 0.25}}}});
  EXPECT_EQ(p.stage, "toy");
  EXPECT_EQ(p.params.dump(),
            R"({"big":1,"count":3,"fast":false,"name":"x","plugin_params":{"radius":0.25},"rate":0.5,"seed":42})");
  EXPECT_EQ(p.inputs, Json::array());
}

// The bytes the stages wrote before their options were structs.
TEST(Options, StageStructsRecordWhatTheStagesRecorded) {
  ClusterStageOptions c;
  EXPECT_EQ(recordedOptions(c).dump(), R"({"max_iterations":100,"max_samples":100000,"seed":1,"tolerance":0.0001})");
  TrainStageOptions t;
  t.classifier = "svm";
  EXPECT_EQ(recordedOptions(t).dump(), R"({"calibration_folds":5,"classifier":"svm"})");
  DetectStageOptions d;
  d.sequence = "train";
  EXPECT_EQ(recordedOptions(d).dump(), R"({"detector":"us","sequence":"train"})");
  DescribeStageOptions s;
  EXPECT_EQ(recordedOptions(s).dump(), R"({"feature":"fpfh"})");
  EncodeStageOptions e;
  EXPECT_EQ(recordedOptions(e).dump(), "{}");
  ImportFeaturesStageOptions i;
  EXPECT_EQ(recordedOptions(i).dump(), "{}") << "the import records what it resolves";
}

TEST(Options, CheckIsAUsageErrorBeforeTheBody) {
  TrainStageOptions t;
  t.calibration_folds = 1;
  EXPECT_THROW(t.check(), Error);
  t.calibration_folds = 0;
  EXPECT_NO_THROW(t.check());
  ValidateStageOptions v;
  EXPECT_NO_THROW(v.check());
  v.folds = 1;
  EXPECT_THROW(v.check(), Error);

  for (const auto& [args, code] : std::vector<std::pair<std::vector<std::string>, int>>{
           {{"toy", "--count", "2", "--fast"}, StageCli::kExitUsage},
           {{"toy", "--count", "050"}, StageCli::kExitUsage},
           {{"toy", "--count", "2"}, 0}}) {
    StageCli cli("toy", "a toy stage");
    Toy o;
    bindOptions(cli, o);
    bool ran = false;
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    EXPECT_EQ(cli.run(static_cast<int>(argv.size()), argv.data(), [&] { ran = true; }), code) << args.back();
    EXPECT_EQ(ran, code == 0);
  }
}
