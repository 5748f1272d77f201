// The commands' enum options (every choice among names) as the user meets them: each name of
// each enum's table is accepted on the command line and in an INI file, any other is refused
// naming the option and the names, and a written INI file reads back to the same value.
#include <fstream>

#include <gtest/gtest.h>

#include "colmap_ext/exe/fv_mst_matching_option_registration.h"
#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/exe/first_order_mapper_command.h"
#include "colmap_ext/exe/gs_train_option_registration.h"
#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/retrieval/fv_mst_matching.h"
#include "colmap_ext/util/file.h"
#include "gs_trainer/train/gs_train_options.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

std::string Key(const std::string& option) { return option.substr(option.find('.') + 1); }

// Every name of Enum through --GsTrain.<option>, then WriteIni, then --project_path.
template <typename Enum>
void ExpectGsTrainChoiceRoundTrips(const std::string& option, Enum GsTrainOptions::*field) {
  for (const EnumName<Enum>& e : EnumNames(Enum{})) {
    testing::TempDir dir;
    const std::string ini = dir.File("gs_train.ini");
    {
      GsTrainOptions o;
      OptionManager m("gs_train");
      RegisterGsTrainOptions(&m, &o);
      ASSERT_TRUE(m.Parse({"--" + option, e.name})) << option << " " << e.name;
      EXPECT_EQ(o.*field, e.value) << option << " " << e.name;
      EXPECT_TRUE(o.Check()) << option << " " << e.name;
      m.WriteIni(ini);
    }
    const std::string text = ReadTextFile(ini);
    EXPECT_NE(text.find("\n" + Key(option) + "=" + e.name + "\n"), std::string::npos) << text;
    for (const EnumName<Enum>& start : EnumNames(Enum{})) {  // whatever the default was
      GsTrainOptions o;
      o.*field = start.value;
      OptionManager m("gs_train");
      RegisterGsTrainOptions(&m, &o);
      ASSERT_TRUE(m.Parse({"--project_path", ini})) << text;
      EXPECT_EQ(o.*field, e.value) << option << " " << e.name;
    }
  }
  GsTrainOptions o;
  OptionManager m("gs_train");
  RegisterGsTrainOptions(&m, &o);
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(m.Parse({"--" + option, "no_such_choice"}));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--" + option + " (command line): 'no_such_choice' is not one of " + EnumNameList<Enum>()),
            std::string::npos)
      << err;
}

TEST(OptionRegistration, GsTrainChoicesRoundTrip) {
  ExpectGsTrainChoiceRoundTrips("GsTrain.device", &GsTrainOptions::device);
  ExpectGsTrainChoiceRoundTrips("GsTrain.importance_attribution", &GsTrainOptions::importance_attribution);
  ExpectGsTrainChoiceRoundTrips("GsTrain.pose_optimizer", &GsTrainOptions::pose_optimizer);
  ExpectGsTrainChoiceRoundTrips("GsTrain.pose_gauge", &GsTrainOptions::pose_gauge);
  ExpectGsTrainChoiceRoundTrips("GsTrain.ba_robust", &GsTrainOptions::ba_robust);
  ExpectGsTrainChoiceRoundTrips("GsTrain.ba_points", &GsTrainOptions::ba_points);
  ExpectGsTrainChoiceRoundTrips("GsTrain.test_pose_fit", &GsTrainOptions::test_pose_fit);
}

TEST(OptionRegistration, GsTrainDefaultsAndNames) {
  // The names of before the options were enums, and the defaults, as -h and the INI file show them.
  GsTrainOptions o;
  OptionManager m("gs_train");
  RegisterGsTrainOptions(&m, &o);
  const std::string help = m.HelpText();
  for (const char* line :
       {"--GsTrain.device arg [auto]\n      compute backend {auto | cpu | cuda}\n",
        "--GsTrain.importance_attribution arg [hits]", "{hits | blend_weight}",
        "--GsTrain.pose_optimizer arg [shared]", "{shared | per_view}", "--GsTrain.pose_gauge arg [first_image]",
        "{first_image | first_train}", "--GsTrain.ba_robust arg [huber]", "{huber | l2}",
        "--GsTrain.ba_points arg [free]", "{free | fixed}", "--GsTrain.test_pose_fit arg [during]",
        "{during | after}", "--GsTrain.background arg [black]"}) {
    EXPECT_NE(help.find(line), std::string::npos) << line << "\n" << help;
  }
  testing::TempDir dir;
  m.WriteIni(dir.File("defaults.ini"));
  const std::string text = ReadTextFile(dir.File("defaults.ini"));
  for (const char* line : {"\ndevice=auto\n", "\nimportance_attribution=hits\n", "\npose_optimizer=shared\n",
                           "\npose_gauge=first_image\n", "\nba_robust=huber\n", "\nba_points=free\n",
                           "\ntest_pose_fit=during\n"}) {
    EXPECT_NE(text.find(line), std::string::npos) << line << "\n" << text;
  }
}

// first_order_mapper's options are registered inside its command:
// ParseFirstOrderMapperSectionOptions parses them as the command would, from the
// command line or from an INI file.
bool ParseMapperOptions(const std::vector<std::string>& args) {
  FirstOrderMapperCommandOptions options;
  return ParseFirstOrderMapperSectionOptions(args, &options);
}

template <typename Enum>
void ExpectMapperChoiceAccepted(const std::string& option) {
  for (const EnumName<Enum>& e : EnumNames(Enum{})) {
    EXPECT_TRUE(ParseMapperOptions({"--" + option, e.name})) << option << " " << e.name;
    testing::TempDir dir;
    const std::string ini = dir.File("mapper.ini");
    std::ofstream(ini) << "[FirstOrderMapper]\n" << Key(option) << "=" << e.name << "\n";
    EXPECT_TRUE(ParseMapperOptions({"--project_path", ini})) << option << " " << e.name;
  }
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(ParseMapperOptions({"--" + option, "no_such_choice"}));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--" + option + " (command line): 'no_such_choice' is not one of " + EnumNameList<Enum>()),
            std::string::npos)
      << err;
}

TEST(OptionRegistration, FirstOrderMapperChoices) {
  ExpectMapperChoiceAccepted<TrackConflictPolicy>("FirstOrderMapper.track_conflict_policy");
  ExpectMapperChoiceAccepted<OutputCameraModel>("FirstOrderMapper.camera_model");
  ExpectMapperChoiceAccepted<SfmDevice>("FirstOrderMapper.device");
  ExpectMapperChoiceAccepted<BundleAdjustmentLoss>("FirstOrderMapper.ba_loss");
  ExpectMapperChoiceAccepted<PrincipalPointMode>("FirstOrderMapper.ba_principal_point");
  ExpectMapperChoiceAccepted<BundleAdjustmentLinearSolver>("FirstOrderMapper.ba_linear_solver");
  // The names of before the options were enums.
  EXPECT_EQ(EnumNameList<TrackConflictPolicy>(), "split | drop");
  EXPECT_EQ(EnumNameList<OutputCameraModel>(), "auto | SIMPLE_PINHOLE | SIMPLE_RADIAL | RADIAL");
  EXPECT_EQ(EnumNameList<SfmDevice>(), "auto | cpu | cuda");
  EXPECT_EQ(EnumNameList<BundleAdjustmentLoss>(), "cauchy | huber | trivial");
  EXPECT_EQ(EnumNameList<PrincipalPointMode>(), "auto | fixed | refine");
  EXPECT_EQ(EnumNameList<BundleAdjustmentLinearSolver>(), "auto | dense_schur | sparse_schur | iterative_schur");
  EXPECT_EQ(EnumNameList<BundleAdjustmentPreconditioner>(), "schur_jacobi | jacobi");
}

TEST(OptionRegistration, FvMstMatchingChoiceRoundTrips) {
  for (const EnumName<DescriptorMatcher>& e : EnumNames(DescriptorMatcher{})) {
    testing::TempDir dir;
    const std::string ini = dir.File("fv_mst_matcher.ini");
    {
      FvMstMatchingOptions o;
      OptionManager m("fv_mst_matcher");
      RegisterFvMstMatchingOptions(&m, &o);
      ASSERT_TRUE(m.Parse({"--FvMstMatching.descriptor_matcher", e.name}));
      EXPECT_EQ(o.descriptor_matcher, e.value);
      m.WriteIni(ini);
    }
    FvMstMatchingOptions o;
    o.descriptor_matcher = e.value == DescriptorMatcher::kColmap ? DescriptorMatcher::kSalientgs : DescriptorMatcher::kColmap;
    OptionManager m("fv_mst_matcher");
    RegisterFvMstMatchingOptions(&m, &o);
    ASSERT_TRUE(m.Parse({"--project_path", ini})) << ReadTextFile(ini);
    EXPECT_EQ(o.descriptor_matcher, e.value) << e.name;
  }
  EXPECT_EQ(EnumNameList<DescriptorMatcher>(), "salientgs | colmap");
}

}  // namespace
}  // namespace salientgs
