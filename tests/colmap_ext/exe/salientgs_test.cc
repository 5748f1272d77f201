// `colmap salientgs` end to end on a small rendered scene, through the built
// front-end: outputs, resumability, the HTML report and its splat viewer in a
// real browser, bad input.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>
#include <tuple>

#include <gtest/gtest.h>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/subprocess.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

struct FrontEndRun {
  int exit_code;
  std::string output;
};

FrontEndRun RunFrontEnd(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> argv = {testing::FrontEndExecutable()};
  argv.insert(argv.end(), args.begin(), args.end());
  SubprocessOptions options;
  options.log_path = log;
  const auto result = RunSubprocess(argv, options);
  return {result.exit_code, ReadTextFile(log)};
}

// The stages' options of the shared run and its reruns: besides the training schedule, a
// non-default option of every section (thread counts: the results do not change) that each
// stage's INI must show.
std::vector<std::string> StageOptions(const std::string& iterations) {
  return {"--SiftExtraction.num_threads", "2", "--SiftMatching.num_threads", "2", "--FvMstMatching.num_threads", "2",
          "--FirstOrderMapper.num_threads", "2", "--GsTrain.iterations", iterations, "--GsTrain.device", "cpu",
          "--GsTrain.log_every", "10"};
}

// `salientgs ARGS` with the image folder and workspace of `dir`.
std::vector<std::string> SalientGsArgs(const testing::TempDir& dir, const std::vector<std::string>& args) {
  std::vector<std::string> all = {"salientgs", "--image_path", dir.File("scene/images"), "--workspace_path",
                                  dir.File("ws")};
  all.insert(all.end(), args.begin(), args.end());
  return all;
}

// One small scene and one pipeline run shared by the tests of this file.
class SalientGsPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::RealColmapExecutable().empty()) return;
    dir_ = new testing::TempDir();
    const FrontEndRun scene = RunFrontEnd(
        {"synthesize_scene", "--output_path", dir_->File("scene"), "--SyntheticScene.num_views", "9",
         "--SyntheticScene.width", "320", "--SyntheticScene.height", "240"},
        dir_->File("scene.log"));
    ASSERT_EQ(scene.exit_code, 0) << scene.output;
    std::vector<std::string> args = StageOptions("60");
    args.insert(args.end(), {"--gt_path", dir_->File("scene/gt"), "--compare_model", dir_->File("scene/gt"),
                             "--compare_seconds", "12"});
    first_run_ = new FrontEndRun(RunFrontEnd(SalientGsArgs(*dir_, args), dir_->File("first.log")));
    if (first_run_->exit_code == 0) first_report_ = new std::string(ReadTextFile(Ws("report.html")));
  }
  static void TearDownTestSuite() {
    delete first_run_;
    delete first_report_;
    delete dir_;
  }
  void SetUp() override {
    SKIP_WITHOUT_COLMAP();
    ASSERT_NE(first_run_, nullptr);
    ASSERT_EQ(first_run_->exit_code, 0) << first_run_->output;
  }
  static std::string Ws(const std::string& rel) { return JoinPaths(dir_->File("ws"), rel); }

  static testing::TempDir* dir_;
  static FrontEndRun* first_run_;
  static std::string* first_report_;  // later tests rewrite report.html
};

testing::TempDir* SalientGsPipeline::dir_ = nullptr;
FrontEndRun* SalientGsPipeline::first_run_ = nullptr;
std::string* SalientGsPipeline::first_report_ = nullptr;

TEST_F(SalientGsPipeline, WritesTheUsualColmapLayout) {
  for (const char* f : {"database.db", "project.ini", "report.html", "sparse/0/cameras.bin", "sparse/0/images.bin",
                        "sparse/0/points3D.bin", "gs/point_cloud.ply", "gs/metrics.json", "gs/training_log.csv"}) {
    EXPECT_TRUE(ExistsFile(Ws(f))) << f;
  }
  const Reconstruction rec = ReadModel(Ws("sparse/0"));
  EXPECT_EQ(rec.NumImages(), 9u) << "every rendered view must be registered";
  EXPECT_GT(rec.NumPoints3D(), 500u);
  const std::string ini = ReadTextFile(Ws("project.ini"));
  EXPECT_NE(ini.find("[GsTrain]\niterations=60"), std::string::npos) << ini;
  // Every stage of ours writes the options it ran with beside its outputs.
  EXPECT_NE(ReadTextFile(Ws("fv_mst_matcher.ini")).find("[FvMstMatching]\nnum_components=64"), std::string::npos);
  EXPECT_NE(ReadTextFile(Ws("sparse/first_order_mapper.ini")).find("[FirstOrderMapper]"), std::string::npos);
  const std::string gs_ini = ReadTextFile(Ws("gs/gs_train.ini"));
  EXPECT_NE(gs_ini.find("\niterations=60\n", gs_ini.find("[GsTrain]")), std::string::npos) << gs_ini;
  // The report's held-out PSNR curve: salientgs asks for 20 evaluations over the run.
  const std::string eval_log = ReadTextFile(Ws("gs/eval_log.csv"));
  EXPECT_EQ(std::count(eval_log.begin(), eval_log.end(), '\n'), 21) << eval_log;
  EXPECT_NE(first_run_->output.find("salientgs summary"), std::string::npos);
  EXPECT_NE(first_run_->output.find("9 images registered"), std::string::npos) << first_run_->output;
}

// salientgs parses each stage's section once and calls the stage in-process with typed
// options: every option given reaches its stage, as the stage's own INI shows, and the
// stage writes the same INI as its command run alone with the same options.
TEST_F(SalientGsPipeline, StageOptionsReachTheirStages) {
  const std::string fv_ini = ReadTextFile(Ws("fv_mst_matcher.ini"));
  EXPECT_NE(fv_ini.find("\nnum_threads=2\n", fv_ini.find("[FvMstMatching]")), std::string::npos) << fv_ini;
  EXPECT_NE(fv_ini.find("[SiftMatching]\nnum_threads=2\n"), std::string::npos) << fv_ini;
  const std::string mapper_ini = ReadTextFile(Ws("sparse/first_order_mapper.ini"));
  EXPECT_NE(mapper_ini.find("[FirstOrderMapper]\nnum_threads=2\n"), std::string::npos) << mapper_ini;
  EXPECT_NE(mapper_ini.find("\nea_prune_thresholds=0.01,0.005\n"), std::string::npos) << mapper_ini;
  const std::string gs_ini = ReadTextFile(Ws("gs/gs_train.ini"));
  const size_t gs_section = gs_ini.find("[GsTrain]");
  // Given, and the two salientgs adds for the report (every 8th image held out, 20 evaluations).
  for (const char* line : {"\niterations=60\n", "\nlog_every=10\n", "\ndevice=cpu\n", "\neval=1\n",
                           "\neval_every=3\n"}) {
    EXPECT_NE(gs_ini.find(line, gs_section), std::string::npos) << line << " in " << gs_ini;
  }
  // The mapper alone, on the same database with the same options: the same INI but for its output path.
  const FrontEndRun alone = RunFrontEnd({"first_order_mapper", "--database_path", Ws("database.db"), "--image_path",
                                         dir_->File("scene/images"), "--output_path", dir_->File("alone"),
                                         "--FirstOrderMapper.num_threads", "2"},
                                        dir_->File("alone.log"));
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  std::string alone_ini = ReadTextFile(JoinPaths(dir_->File("alone"), "first_order_mapper.ini"));
  const std::string alone_output = "output_path=" + dir_->File("alone") + "\n";
  ASSERT_NE(alone_ini.find(alone_output), std::string::npos) << alone_ini;
  alone_ini.replace(alone_ini.find(alone_output), alone_output.size(), "output_path=" + Ws("sparse") + "\n");
  EXPECT_EQ(alone_ini, mapper_ini);
}

TEST_F(SalientGsPipeline, SecondRunSkipsCurrentStagesAndOverwriteRedoesThem) {
  const FrontEndRun again = RunFrontEnd(SalientGsArgs(*dir_, StageOptions("60")), dir_->File("second.log"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const std::regex skipped("skipped; --overwrite 1 redoes it");
  const auto count = std::distance(std::sregex_iterator(again.output.begin(), again.output.end(), skipped),
                                   std::sregex_iterator());
  EXPECT_EQ(count, 5) << again.output;
  // A changed training option reruns only the training stage.
  std::vector<std::string> changed_args = StageOptions("40");
  changed_args.insert(changed_args.end(), {"--skip_training", "0"});
  const FrontEndRun changed = RunFrontEnd(SalientGsArgs(*dir_, changed_args), dir_->File("third.log"));
  ASSERT_EQ(changed.exit_code, 0) << changed.output;
  const auto count2 = std::distance(std::sregex_iterator(changed.output.begin(), changed.output.end(), skipped),
                                    std::sregex_iterator());
  EXPECT_EQ(count2, 4) << changed.output;
}

TEST_F(SalientGsPipeline, ReportRendersInChromium) {
  const auto chromium = FindOnPath("chromium");
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (scripts/install_deps.sh installs it)";
  testing::TempDir profile;
  SubprocessOptions options;
  options.log_path = dir_->File("chromium.log");
  const std::string dom_path = dir_->File("dom.html");
  const std::string cmd = "'" + chromium[0] +
                          "' --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                          "--disable-background-networking --disable-component-update --disable-sync "
                          "--user-data-dir='" + profile.path() + "' --virtual-time-budget=5000 --dump-dom 'file://" +
                          Ws("report.html") + "' > '" + dom_path + "'";
  const auto result = RunSubprocess({"sh", "-c", cmd}, options);
  ASSERT_EQ(result.exit_code, 0) << result.Tail();
  const std::string dom = ReadTextFile(dom_path);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, std::regex("data-images-ok=\"(\\d+)\" data-images-broken=\"(\\d+)\"")))
      << dom.substr(0, 2000);
  EXPECT_GE(std::stoi(m[1]), 1) << "the held-out renders must load";
  EXPECT_EQ(std::stoi(m[2]), 0);
  EXPECT_NE(dom.find("<svg"), std::string::npos) << "camera layout plot";
  EXPECT_NE(dom.find("first_order_mapper"), std::string::npos);
  EXPECT_NE(dom.find("Training curves"), std::string::npos) << "curves from training_log.csv";
}

TEST_F(SalientGsPipeline, ReportAnswersIsThisGood) {
  const std::string& html = *first_report_;
  for (const char* id : {"viewer", "pose-change", "per-view", "curves", "comparison"}) {
    EXPECT_NE(html.find(std::string("<section id=\"") + id + "\">"), std::string::npos) << id;
  }
  // Every held-out view has a row, and the worst one its render, photo and error map.
  EXPECT_NE(html.find("<td>view_000.png</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>view_008.png</td>"), std::string::npos);
  for (const char* f : {"worst_view_render.png", "worst_view_photo.png", "worst_view_error.png", "scene.js",
                        "report_viewer.js"}) {
    EXPECT_TRUE(ExistsFile(Ws(std::string("report_files/") + f))) << f;
  }
  // A photo per camera of the model the Gaussians were trained with.
  EXPECT_EQ(ListFileNames(Ws("report_files/photos")).size(), ReadModel(Ws("gs/sparse/0")).NumImages());
  // Against the ground truth: error columns; the ground truth compared with itself scores 100 %.
  EXPECT_NE(html.find("rotation error refined"), std::string::npos);
  EXPECT_NE(html.find("<td>100.0 / 100.0 / 100.0</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>12.0s</td>"), std::string::npos) << "the compared model's time";
  EXPECT_NE(html.find("held-out PSNR (dB)"), std::string::npos);
  EXPECT_NE(html.find("Gaussians</text>"), std::string::npos);
}

// As a person who double-clicks report.html: file://, no relaxed file access,
// WebGL in software. The browser check (report_browser_check.js, driven by
// playwright-core from the viewer's npm packages) must run: scripts/install_deps.sh installs both.
TEST_F(SalientGsPipeline, ViewerShowsTheTrainedSceneInChromium) {
  const char* source = std::getenv("SALIENTGS_SOURCE_DIR");
  ASSERT_NE(source, nullptr);
  const auto node = FindOnPath("node");
  ASSERT_FALSE(node.empty()) << "node is missing: run scripts/install_deps.sh";
  const std::string modules = JoinPaths(source, "colmap_ext/exe/report_viewer/node_modules");
  ASSERT_TRUE(ExistsDir(JoinPaths(modules, "playwright-core"))) << "run scripts/install_deps.sh";
  SubprocessOptions options;
  options.log_path = dir_->File("browser.log");
  const std::string screenshot = dir_->File("report.png");
  const auto result = RunSubprocess({"env", "SALIENTGS_VIEWER_NODE_MODULES=" + modules, node[0],
                                     JoinPaths(source, "tests/colmap_ext/exe/report_browser_check.js"),
                                     Ws("report.html"), screenshot},
                                    options);
  const std::string findings = ReadTextFile(dir_->File("browser.log"));
  std::cout << findings << std::endl;
  EXPECT_EQ(result.exit_code, 0) << findings;
  EXPECT_NE(findings.find("\"ok\":true"), std::string::npos) << findings;
  EXPECT_NE(findings.find("\"errors\":[]"), std::string::npos) << "console errors: " << findings;
  EXPECT_GT(ReadBitmap(screenshot).width, 0);
}

// A workspace that is the image folder itself: a second run must not take the renders,
// undistorted images or anything else we wrote there as photos (it used to register 26 "images").
TEST(SalientGs, WorkspaceInsideTheImageFolderNeverEatsItsOutputs) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  const FrontEndRun scene = RunFrontEnd({"synthesize_scene", "--output_path", dir.File("scene"),
                                         "--SyntheticScene.num_views", "8", "--SyntheticScene.width", "320",
                                         "--SyntheticScene.height", "240"},
                                        dir.File("scene.log"));
  ASSERT_EQ(scene.exit_code, 0) << scene.output;
  const std::string x = dir.File("scene/images");
  const std::vector<std::string> run_args = {"salientgs", "--image_path", x, "--workspace_path", x,
                                             "--SiftExtraction.num_threads", "2", "--GsTrain.iterations", "20",
                                             "--GsTrain.device", "cpu"};
  const FrontEndRun first = RunFrontEnd(run_args, dir.File("first.log"));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("not taken as photos"), std::string::npos) << first.output;
  ASSERT_TRUE(ExistsDir(JoinPaths(x, "gs/renders")));
  ASSERT_TRUE(ExistsDir(JoinPaths(x, "report_files/photos")));  // the report's JPEGs are no photos either
  // Nothing changed among the photos: every stage is current.
  const FrontEndRun second = RunFrontEnd(run_args, dir.File("second.log"));
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("8 images, "), std::string::npos) << second.output;
  EXPECT_EQ(second.output.find("stage feature_extractor failed"), std::string::npos);
  // Redoing the extraction reads the same 8 photos, with our outputs in place beside them.
  std::vector<std::string> redo = run_args;
  redo.insert(redo.end(), {"--overwrite", "1", "--skip_training", "1"});
  const FrontEndRun third = RunFrontEnd(redo, dir.File("third.log"));
  ASSERT_EQ(third.exit_code, 0) << third.output;
  EXPECT_NE(third.output.find("8 images, "), std::string::npos) << third.output;
  EXPECT_LE(ReadModel(JoinPaths(x, "sparse/0")).NumImages(), 8u);
}

// The pids of the processes whose parent is `parent` (from /proc).
std::vector<pid_t> ChildrenOf(pid_t parent) {
  std::vector<pid_t> children;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || !std::isdigit(static_cast<unsigned char>(name[0]))) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    // pid (comm) state ppid ...: comm may hold spaces, so parse after the last ')'.
    const size_t close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) children.push_back(std::stoi(name));
  }
  return children;
}

// SIGINT to salientgs alone (as a job manager sends it) stops its COLMAP child too, waits for
// it, removes the temporary database and exits 128 + 2.
TEST(SalientGs, InterruptStopsTheColmapChildAndCleansUp) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  const FrontEndRun scene = RunFrontEnd({"synthesize_scene", "--output_path", dir.File("scene"),
                                         "--SyntheticScene.num_views", "10", "--SyntheticScene.width", "400",
                                         "--SyntheticScene.height", "300"},
                                        dir.File("scene.log"));
  ASSERT_EQ(scene.exit_code, 0) << scene.output;
  const std::string ws = dir.File("ws");
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(dir.File("run.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    setpgid(0, 0);  // its own group: only the signal we send reaches it
    const std::string exe = testing::FrontEndExecutable(), images = dir.File("scene/images");
    execl(exe.c_str(), exe.c_str(), "salientgs", "--image_path", images.c_str(), "--workspace_path", ws.c_str(),
          "--SiftExtraction.num_threads", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for the feature_extractor child.
  pid_t child = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  while (child == 0 && std::chrono::steady_clock::now() < deadline) {
    for (pid_t c : ChildrenOf(pid)) {
      std::ifstream cmdline("/proc/" + std::to_string(c) + "/cmdline");
      const std::string args((std::istreambuf_iterator<char>(cmdline)), std::istreambuf_iterator<char>());
      // The extraction itself, not the `feature_extractor -h` of the option check before it.
      if (args.find("feature_extractor") != std::string::npos && args.find("--database_path") != std::string::npos)
        child = c;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_NE(child, 0) << ReadTextFile(dir.File("run.log"));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "salientgs must exit, not die of the signal";
  EXPECT_EQ(WEXITSTATUS(status), 130) << ReadTextFile(dir.File("run.log"));
  EXPECT_NE(kill(child, 0), 0) << "the COLMAP child " << child << " is still running";
  EXPECT_NE(ReadTextFile(dir.File("run.log")).find("interrupted by signal 2"), std::string::npos);
  for (const auto& entry : std::filesystem::directory_iterator(ws))
    EXPECT_EQ(entry.path().filename().string().find(".database.db.tmp."), std::string::npos) << entry.path();
  EXPECT_FALSE(ExistsFile(JoinPaths(ws, "database.db")));
}

// Photos of two unrelated scenes: the summary names both components and which one is trained.
TEST(SalientGs, SeveralComponentsAreReported) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  std::filesystem::create_directories(dir.File("both"));
  for (const auto& [name, seed, views] : {std::tuple<std::string, std::string, int>{"a", "1", 8}, {"b", "7", 8}}) {
    const FrontEndRun scene = RunFrontEnd({"synthesize_scene", "--output_path", dir.File(name),
                                           "--SyntheticScene.num_views", std::to_string(views),
                                           "--SyntheticScene.width", "320", "--SyntheticScene.height", "240",
                                           "--SyntheticScene.seed", seed},
                                          dir.File(name + ".log"));
    ASSERT_EQ(scene.exit_code, 0) << scene.output;
    for (const std::string& f : ListFileNames(dir.File(name + "/images")))
      std::filesystem::copy_file(dir.File(name + "/images/" + f), dir.File("both/" + name + "_" + f));
  }
  const FrontEndRun run = RunFrontEnd({"salientgs", "--image_path", dir.File("both"), "--workspace_path",
                                       dir.File("ws"), "--skip_training", "1", "--SiftExtraction.num_threads", "2"},
                                      dir.File("run.log"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("the view graph fell into 2 components, reconstructed as"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("of 16 registered in all); the largest"), std::string::npos) << run.output;
  EXPECT_TRUE(ExistsDir(dir.File("ws/sparse/1")));
}

// Files COLMAP cannot read are named in salientgs's own output, not dropped in silence.
TEST(SalientGs, UnreadableImagesAreListed) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  const FrontEndRun scene = RunFrontEnd({"synthesize_scene", "--output_path", dir.File("scene"),
                                         "--SyntheticScene.num_views", "6", "--SyntheticScene.width", "320",
                                         "--SyntheticScene.height", "240"},
                                        dir.File("scene.log"));
  ASSERT_EQ(scene.exit_code, 0) << scene.output;
  std::ofstream(dir.File("scene/images/empty.jpg")) << "";
  std::ofstream(dir.File("scene/images/text.png")) << "not an image";
  const FrontEndRun run = RunFrontEnd({"salientgs", "--image_path", dir.File("scene/images"), "--workspace_path",
                                       dir.File("ws"), "--skip_training", "1", "--SiftExtraction.num_threads", "2"},
                                      dir.File("run.log"));
  EXPECT_NE(run.output.find("COLMAP could not read 2 of 8 image files: empty.jpg text.png"), std::string::npos)
      << run.output;
}

// Every stage's options are checked before the first stage runs, naming the bad one.
TEST(SalientGs, StageOptionsAreCheckedBeforeAnythingRuns) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  std::filesystem::create_directories(dir.File("images"));
  std::ofstream(dir.File("images/a.png")) << "never decoded: the options fail first";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--GsTrain.bogus", "1"}, "GsTrain.bogus"},
      {{"--GsTrain.iterations", "-5"}, "iterations"},
      {{"--FirstOrderMapper.nonsense", "2"}, "FirstOrderMapper.nonsense"},
      {{"--FvMstMatching.num_neighbors", "-1"}, "num_neighbors"},
      {{"--SiftMatching.bogus", "1"}, "SiftMatching.bogus"},
      {{"--SiftExtraction.bogus", "1"}, "SiftExtraction.bogus"},
  };
  for (const auto& [extra, needle] : cases) {
    std::vector<std::string> args = {"salientgs", "--image_path", dir.File("images"), "--workspace_path",
                                     dir.File("ws")};
    args.insert(args.end(), extra.begin(), extra.end());
    const FrontEndRun run = RunFrontEnd(args, dir.File("run.log"));
    EXPECT_EQ(run.exit_code, 1) << needle << ": " << run.output;
    EXPECT_NE(run.output.find(needle), std::string::npos) << run.output;
    EXPECT_EQ(run.output.find("== salientgs [1/"), std::string::npos) << "a stage ran: " << run.output;
    EXPECT_FALSE(ExistsFile(dir.File("ws/database.db")));
  }
}

TEST(SalientGs, BadInputIsAClearErrorPerStage) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  std::filesystem::create_directories(dir.File("empty"));
  FrontEndRun run = RunFrontEnd({"salientgs", "--image_path", dir.File("empty"), "--workspace_path", dir.File("ws")},
                                dir.File("a.log"));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("--image_path"), std::string::npos) << run.output;
  run = RunFrontEnd({"salientgs", "--image_path", dir.File("missing"), "--workspace_path", dir.File("ws")},
                    dir.File("b.log"));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("missing"), std::string::npos) << run.output;
  // Files that are not images: COLMAP extracts nothing; the matcher stage must say why and stop.
  std::filesystem::create_directories(dir.File("junk"));
  for (int i = 0; i < 3; ++i) std::ofstream(dir.File("junk/" + std::to_string(i) + ".jpg")) << "not a jpeg";
  run = RunFrontEnd({"salientgs", "--image_path", dir.File("junk"), "--workspace_path", dir.File("ws2")},
                    dir.File("c.log"));
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("ERROR: stage"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace salientgs
