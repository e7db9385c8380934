// Marker sets that real systems use, made from the shared recordings by selecting and
// renaming markers with `kata convert --markers LABEL=NEW`, through `kata inspect
// --groups` and `kata train`: Vicon Plug-in Gait from the CMU 41-marker C3D, and a
// six-tracker rig (head, hands, waist, feet) from HDM05's skeleton joints, played
// against the independent truth of ../shared/data/truth.
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/mocap_data.hpp"
#include "tests/tools/kata_command.hpp"

namespace kata {
namespace {

using test::CommandResult;
using test::kata;

// Which source marker stands for which: CMU's 41-marker protocol is Plug-in Gait's but
// for four names (its front and back waist markers are the iliac spines, RBAC is RBAK,
// the shin marker is the tibia's) and the fifth metatarsal, which Plug-in Gait has not.
const std::vector<std::pair<const char*, const char*>> kCmuToPlugInGait = {
    {"LFHD", "LFHD"}, {"RFHD", "RFHD"}, {"LBHD", "LBHD"}, {"RBHD", "RBHD"}, {"C7", "C7"},     {"T10", "T10"},
    {"CLAV", "CLAV"}, {"STRN", "STRN"}, {"RBAC", "RBAK"}, {"LSHO", "LSHO"}, {"LUPA", "LUPA"}, {"LELB", "LELB"},
    {"LFRM", "LFRM"}, {"LWRA", "LWRA"}, {"LWRB", "LWRB"}, {"LFIN", "LFIN"}, {"RSHO", "RSHO"}, {"RUPA", "RUPA"},
    {"RELB", "RELB"}, {"RFRM", "RFRM"}, {"RWRA", "RWRA"}, {"RWRB", "RWRB"}, {"RFIN", "RFIN"}, {"LFWT", "LASI"},
    {"RFWT", "RASI"}, {"LBWT", "LPSI"}, {"RBWT", "RPSI"}, {"LTHI", "LTHI"}, {"LKNE", "LKNE"}, {"LSHN", "LTIB"},
    {"LANK", "LANK"}, {"LHEE", "LHEE"}, {"LTOE", "LTOE"}, {"RTHI", "RTHI"}, {"RKNE", "RKNE"}, {"RSHN", "RTIB"},
    {"RANK", "RANK"}, {"RHEE", "RHEE"}, {"RTOE", "RTOE"}};

// A six-tracker rig from the ASF skeleton's joints: the head's top, the hands, the root
// (the waist tracker) and the feet, under the role names VR runtimes give them.
const std::vector<std::pair<const char*, const char*>> kAsfToSixTrackers = {
    {"head", "Head"},  {"lhand", "LeftHand"}, {"rhand", "RightHand"},
    {"root", "Waist"}, {"lfoot", "LeftFoot"}, {"rfoot", "RightFoot"}};

std::string marker_list(const std::vector<std::pair<const char*, const char*>>& table, const std::string& prefix) {
  std::string out;
  for (const auto& [from, to] : table) out += (out.empty() ? "" : ",") + prefix + from + "=" + to;
  return out;
}

class MarkerSets : public test::RealData {
 protected:
  std::string dir_;
  void SetUp() override {
    test::RealData::SetUp();
    dir_ = test::process_temp_dir("kata-marker-sets");
    std::filesystem::create_directories(dir_);
  }
  nlohmann::json groups_of(const std::string& file) {
    const CommandResult run = kata("inspect --groups --json " + file);
    EXPECT_EQ(run.exit_code, 0) << run.out;
    return nlohmann::json::parse(run.out)["groups"];
  }
  nlohmann::json train(const std::string& plan_text, const std::string& name) {
    {
      std::ofstream plan(dir_ + "/" + name + ".toml");
      plan << plan_text;
    }
    const CommandResult run = kata("train " + dir_ + "/" + name + ".toml -o " + dir_ + "/" + name +
                                   ".tables --no-leave-one-out --report " + dir_ + "/" + name + ".json");
    EXPECT_EQ(run.exit_code, 0) << run.out;
    std::ifstream report(dir_ + "/" + name + ".json");
    return nlohmann::json::parse(report);
  }
};

TEST_F(MarkerSets, PlugInGaitFromTheCmuC3dIsGroupedAndTrainsAsTheCmuLabelsDo) {
  const std::string c3d = path("c3d/cmu_135_02.c3d");
  const std::string pig = dir_ + "/pig.trc";
  const CommandResult convert =
      kata("convert " + c3d + " --markers " + marker_list(kCmuToPlugInGait, "male:") + " -o " + pig);
  ASSERT_EQ(convert.exit_code, 0) << convert.out;
  const nlohmann::json groups = groups_of(pig);
  EXPECT_EQ(groups["set"], "plug-in-gait");
  EXPECT_EQ(groups["order"].size(), 15u);
  EXPECT_TRUE(groups["ungrouped"].empty()) << groups.dump();
  EXPECT_EQ(groups["parts"]["pelvis"], (std::vector<std::string>{"LASI", "RASI", "LPSI", "RPSI"}));
  EXPECT_EQ(groups_of(c3d)["set"], "cmu41");

  // The same take as the actor's skeleton (CMU 135_02, Empi), its first 8 s.
  const std::string cmu = path("asfamc/cmu135");
  const auto plan = [&](const std::string& user) {
    return "rate_hz = 30\n[[motion]]\nname = \"empi\"\nactor = { file = \"" + cmu + "/135_02.amc\", skeleton = \"" +
           cmu + "/135.asf\", frames = [0, 960] }\nusers = [ { file = \"" + user + "\", frames = [0, 960] } ]\n";
  };
  const nlohmann::json as_pig = train(plan(pig), "pig"), as_cmu = train(plan(c3d), "cmu");
  const auto& p = as_pig["motions"][0]["primitives"];
  const auto& c = as_cmu["motions"][0]["primitives"];
  ASSERT_EQ(p.size(), c.size());
  ASSERT_GE(p.size(), 3u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    // The actor's primitives are the same; the user's fit is as good (the two sets
    // differ by LMT5/RMT5 only).
    EXPECT_EQ(p[i]["start"], c[i]["start"]);
    EXPECT_EQ(p[i]["objective_group"], c[i]["objective_group"]);
    EXPECT_GE(p[i]["r2"].get<double>(), 0.99);
  }
}

TEST_F(MarkerSets, TablesFromTheCmuC3dRunOnTheHdm05C3dWithoutAMarkerMap) {
  // CMU labels its markers "male:LFHD", HDM05 "Bastian:LFHD": the same protocol under
  // two subjects' prefixes.
  const std::string cmu = path("asfamc/cmu135");
  const nlohmann::json report = train("rate_hz = 30\n[[motion]]\nname = \"empi\"\nactor = { file = \"" + cmu +
                                          "/135_02.amc\", skeleton = \"" + cmu +
                                          "/135.asf\", frames = [0, 960] }\n"
                                          "users = [ { file = \"" +
                                          path("c3d/cmu_135_02.c3d") + "\", frames = [0, 960] } ]\n",
                                      "cmu-c3d");
  const std::string tables = dir_ + "/cmu-c3d.tables";
  const CommandResult inspect = kata("inspect --json " + tables);
  ASSERT_EQ(inspect.exit_code, 0) << inspect.out;
  const auto markers = nlohmann::json::parse(inspect.out)["user_markers"];
  ASSERT_FALSE(markers.empty()) << inspect.out;
  EXPECT_EQ(markers[0].get<std::string>().rfind("male:", 0), 0u) << markers.dump();
  const std::string hdm05 = path("c3d/HDM_bd_05-01_01_120.c3d");
  ASSERT_NE(kata("inspect " + hdm05).out.find("Bastian:LFHD"), std::string::npos);

  const CommandResult eval = kata("eval --tables " + tables + " --input " + hdm05);
  EXPECT_EQ(eval.exit_code, 0) << eval.out;
  const CommandResult run = kata("run --tables " + tables + " --source replay:" + hdm05 +
                                 " --replay-pace loop --rate 300 --frames 300 --sink udp:127.0.0.1:9");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("frames in 300 stepped 300"), std::string::npos) << run.out;
}

TEST_F(MarkerSets, AMarkerMapCoversNamesThatDifferByMoreThanAPrefix) {
  // The same tables (CMU C3D, "male:" labels) against HDM05's C3D renamed to Plug-in
  // Gait's names (LFWT is LASI, RBAC is RBAK, ...), the fifth metatarsals kept.
  const std::string cmu = path("asfamc/cmu135");
  train("rate_hz = 30\n[[motion]]\nname = \"empi\"\nactor = { file = \"" + cmu + "/135_02.amc\", skeleton = \"" + cmu +
            "/135.asf\", frames = [0, 960] }\nusers = [ { file = \"" + path("c3d/cmu_135_02.c3d") +
            "\", frames = [0, 960] } ]\n",
        "map");
  const std::string tables = dir_ + "/map.tables";
  const std::string pig = dir_ + "/bastian-pig.trc";
  const CommandResult convert =
      kata("convert " + path("c3d/HDM_bd_05-01_01_120.c3d") + " --markers " +
           marker_list(kCmuToPlugInGait, "Bastian:") + ",Bastian:LMT5=LMT5,Bastian:RMT5=RMT5 -o " + pig);
  ASSERT_EQ(convert.exit_code, 0) << convert.out;

  const CommandResult unmapped = kata("eval --tables " + tables + " --input " + pig);
  EXPECT_EQ(unmapped.exit_code, 1) << unmapped.out;
  EXPECT_NE(unmapped.out.find("no marker 'male:RBAC'"), std::string::npos) << unmapped.out;

  const std::string map = dir_ + "/pig.toml";
  {
    std::ofstream out(map);
    for (const auto& [from, to] : kCmuToPlugInGait) {
      if (std::string(from) != to) out << "\"male:" << from << "\" = \"" << to << "\"\n";
    }
  }
  const CommandResult mapped = kata("eval --tables " + tables + " --input " + pig + " --marker-map " + map);
  EXPECT_EQ(mapped.exit_code, 0) << mapped.out;
  const CommandResult run = kata("run --tables " + tables + " --source replay:" + pig + " --marker-map " + map +
                                 " --replay-pace loop --rate 300 --frames 300 --sink udp:127.0.0.1:9");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("frames in 300 stepped 300"), std::string::npos) << run.out;

  {
    std::ofstream out(dir_ + "/bad.toml");
    out << "\"male:LFWT\" = \"LASI\"\n\"NOPE\" = \"X\"\n";
  }
  const CommandResult unknown =
      kata("eval --tables " + tables + " --input " + pig + " --marker-map " + dir_ + "/bad.toml");
  EXPECT_EQ(unknown.exit_code, 1) << unknown.out;
  EXPECT_NE(unknown.out.find("'NOPE' is not one of the tables' user markers"), std::string::npos) << unknown.out;
  {
    std::ofstream out(dir_ + "/number.toml");
    out << "\"male:LFWT\" = 3\n";
  }
  const CommandResult number =
      kata("eval --tables " + tables + " --input " + pig + " --marker-map " + dir_ + "/number.toml");
  EXPECT_EQ(number.exit_code, 1) << number.out;
  EXPECT_NE(number.out.find("number.toml:1:"), std::string::npos) << number.out;
  EXPECT_NE(number.out.find("must be a string"), std::string::npos) << number.out;
}

TEST_F(MarkerSets, SixTrackersTrainAndPlayAKickNearlyAsTheFullSetDoes) {
  const std::string kick = path("asfamc/hdm05_kickLFront");
  const auto take = [&](const char* who, const char* number) {
    return kick + "/HDM_" + who + "_kickLFront1Reps_" + number + "_120.amc --skeleton " + kick + "/HDM_" + who + ".asf";
  };
  const char* numbers[] = {"013", "014", "015", "016", "017", "018"};
  for (const char* n : numbers) {
    ASSERT_EQ(kata("convert " + take("dg", n) + " --rate 30 -o " + dir_ + "/full" + n + ".trc").exit_code, 0);
    const CommandResult six = kata("convert " + take("dg", n) + " --rate 30 --markers " +
                                   marker_list(kAsfToSixTrackers, "") + " -o " + dir_ + "/six" + n + ".trc");
    ASSERT_EQ(six.exit_code, 0) << six.out;
  }
  const nlohmann::json groups = groups_of(dir_ + "/six015.trc");
  EXPECT_EQ(groups["set"], "trackers6");
  EXPECT_EQ(groups["root"], "pelvis");
  EXPECT_EQ(groups["order"].size(), 6u);

  struct Figures {
    double median, pose_p90;
  };
  const auto play = [&](const std::string& set) {
    train("rate_hz = 30\n[[motion]]\nname = \"kick\"\nactor = { file = \"" + kick +
              "/HDM_bd_kickLFront1Reps_001_120.amc\", "
              "skeleton = \"" +
              kick + "/HDM_bd.asf\" }\nusers = [ { file = \"" + dir_ + "/" + set + "013.trc\" }, { file = \"" + dir_ +
              "/" + set + "014.trc\" } ]\n",
          set);
    {
      std::ofstream seq(dir_ + "/" + set + "-seq.toml");
      for (const char* n : {"015", "016", "017", "018"}) {
        seq << "[[play]]\nmotion = \"kick\"\nfile = \"" << dir_ << "/" << set << n << ".trc\"\ntruth = \""
            << test::truth_file(std::string("kick_dg") + n + "_vs_bd001.csv") << "\"\ntruth_rate_hz = 30\n";
      }
    }
    const CommandResult eval = kata("eval --tables " + dir_ + "/" + set + ".tables --sequence " + dir_ + "/" + set +
                                    "-seq.toml --reset-each-play --json");
    EXPECT_EQ(eval.exit_code, 0) << eval.out;
    const auto e = nlohmann::json::parse(eval.out)["frame_error"];
    return Figures{e["median"].get<double>(), e["pose_p90_mm"].get<double>()};
  };
  const Figures full = play("full"), six = play("six");
  // The goal for six trackers (docs/method.md, "Fewer markers"): frame error
  // median <= 3 and pose p90 at most 1.3 times the full set's, over the whole takes.
  // Measured: full 1 / 103.5 mm, six 1 / 76.4 mm (with the phase pairs before
  // 2026-12-25: 1 / 76 each).
  std::printf("  dg's kicks, full set: frame median %.0f, pose p90 %.1f mm; six trackers: %.0f, %.1f mm\n", full.median,
              full.pose_p90, six.median, six.pose_p90);
  EXPECT_LE(six.median, 3.0);
  EXPECT_LE(six.pose_p90, 1.3 * full.pose_p90) << "full " << full.pose_p90 << " mm";

  // Five (no waist) train too, from the head as origin; kata train warns of the
  // primitive whose fit does not carry to the take left out (measured: 22-36, -0.187;
  // -0.076 when training paired by phase).
  for (const char* n : {"013", "014"}) {
    ASSERT_EQ(kata("convert " + take("dg", n) +
                   " --rate 30 --markers head=Head,lhand=LeftHand,rhand=RightHand,lfoot=LeftFoot,rfoot=RightFoot -o " +
                   dir_ + "/five" + n + ".trc")
                  .exit_code,
              0);
  }
  {
    std::ofstream plan(dir_ + "/five.toml");
    plan << "rate_hz = 30\n[[motion]]\nname = \"kick\"\nactor = { file = \"" << kick
         << "/HDM_bd_kickLFront1Reps_001_120.amc\", "
         << "skeleton = \"" << kick << "/HDM_bd.asf\" }\nusers = [ { file = \"" << dir_
         << "/five013.trc\" }, { file = \"" << dir_ << "/five014.trc\" } ]\n";
  }
  const CommandResult five = kata("train " + dir_ + "/five.toml -o " + dir_ + "/five.tables --no-leave-one-out");
  ASSERT_EQ(five.exit_code, 0) << five.out;
  EXPECT_NE(five.out.find("grouping trackers6 (5 parts"), std::string::npos) << five.out;
  EXPECT_NE(five.out.find("origin: head"), std::string::npos) << five.out;
  EXPECT_NE(five.out.find("warning: motion 'kick', primitive 22-36: predictive R2 -0."), std::string::npos) << five.out;

  // Without a foot there is no body to place: refused, naming what is missing.
  const CommandResult no_foot =
      kata("convert " + take("dg", "013") +
           " --rate 30 --markers head=Head,lhand=LeftHand,rhand=RightHand,root=Waist,lfoot=LeftFoot -o " + dir_ +
           "/five.trc");
  ASSERT_EQ(no_foot.exit_code, 0);
  const CommandResult refused = kata("inspect --groups " + dir_ + "/five.trc");
  EXPECT_EQ(refused.exit_code, 1) << refused.out;
  EXPECT_NE(refused.out.find("the closest, trackers6, finds no marker for right_foot"), std::string::npos)
      << refused.out;
}

// Labels no built-in set knows: kata finds the parts, or the plan names them; a part kata does not know,
// and a set without a foot, are refused naming them; so is a rename that would label
// two markers alike.
TEST_F(MarkerSets, APlanNamesThePartsOfLabelsNoBuiltInSetKnows) {
  const std::string kick = path("asfamc/hdm05_kickLFront");
  for (const char* n : {"013", "014"}) {
    const CommandResult run =
        kata("convert " + kick + "/HDM_dg_kickLFront1Reps_" + n + "_120.amc --skeleton " + kick +
             "/HDM_dg.asf --rate 30 --markers head=T1,lhand=T2,rhand=T3,root=T4,lfoot=T5,rfoot=T6 -o " + dir_ + "/t" +
             n + ".trc");
    ASSERT_EQ(run.exit_code, 0) << run.out;
  }
  const std::string body = "[[motion]]\nname = \"kick\"\nactor = { file = \"" + kick +
                           "/HDM_bd_kickLFront1Reps_001_120.amc\", skeleton = \"" + kick +
                           "/HDM_bd.asf\" }\nusers = [ { file = \"" + dir_ + "/t013.trc\" }, { file = \"" + dir_ +
                           "/t014.trc\" } ]\n";
  const auto write = [&](const std::string& name, const std::string& groups) {
    std::ofstream plan(dir_ + "/" + name);
    plan << "rate_hz = 30\n" << groups << "\n" << body;
    return dir_ + "/" + name;
  };
  const std::string parts =
      "head = [\"T1\"], left_hand = [\"T2\"], right_hand = [\"T3\"], pelvis = [\"T4\"], left_foot = [\"T5\"]";
  // Unnamed, the parts are found from the data (one tracker each: the head highest,
  // the feet lowest, the hands moving most against the head, the waist what is left).
  const CommandResult found = kata("inspect --groups --json " + dir_ + "/t013.trc");
  ASSERT_EQ(found.exit_code, 0) << found.out;
  const auto groups = nlohmann::json::parse(found.out)["groups"];
  EXPECT_EQ(groups["set"], "found");
  EXPECT_EQ(groups["parts"]["head"], std::vector<std::string>{"T1"});
  EXPECT_EQ(groups["parts"]["left_hand"], std::vector<std::string>{"T2"});
  EXPECT_EQ(groups["parts"]["right_hand"], std::vector<std::string>{"T3"});
  EXPECT_EQ(groups["parts"]["pelvis"], std::vector<std::string>{"T4"});
  EXPECT_EQ(groups["parts"]["left_foot"], std::vector<std::string>{"T5"});
  EXPECT_EQ(groups["parts"]["right_foot"], std::vector<std::string>{"T6"});
  const CommandResult unnamed =
      kata("train " + write("none.toml", "") + " -o " + dir_ + "/x.tables --no-leave-one-out");
  EXPECT_EQ(unnamed.exit_code, 0) << unnamed.out;
  const CommandResult named = kata("train " + write("named.toml", "groups = { " + parts + ", right_foot = [\"T6\"] }") +
                                   " -o " + dir_ + "/named.tables --no-leave-one-out");
  EXPECT_EQ(named.exit_code, 0) << named.out;
  EXPECT_NE(named.out.find("T5.z"), std::string::npos) << named.out;  // the kicking foot predicts the kick
  const CommandResult footless = kata("train " + write("footless.toml", "groups = { " + parts + " }") + " -o " + dir_ +
                                      "/x.tables --no-leave-one-out");
  EXPECT_EQ(footless.exit_code, 1);
  EXPECT_NE(footless.out.find("no marker for right_foot"), std::string::npos) << footless.out;
  const CommandResult unknown =
      kata("train " + write("unknown.toml", "groups = { " + parts + ", right_toe = [\"T6\"] }") + " -o " + dir_ +
           "/x.tables --no-leave-one-out");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.out.find("groups.right_toe: unknown part"), std::string::npos) << unknown.out;
  const CommandResult twice = kata("convert " + dir_ + "/t013.trc --markers T1=A,T2=A -o " + dir_ + "/x.trc");
  EXPECT_EQ(twice.exit_code, 1);
  EXPECT_NE(twice.out.find("'A' would appear twice"), std::string::npos) << twice.out;
}

}  // namespace
}  // namespace kata
