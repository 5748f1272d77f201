// GoogleTest main: glog to stderr, errors only unless GLOG_v / GLOG_minloglevel say otherwise.
#include <glog/logging.h>
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  if (!std::getenv("GLOG_minloglevel")) FLAGS_minloglevel = 1;
  google::InitGoogleLogging(argv[0]);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
