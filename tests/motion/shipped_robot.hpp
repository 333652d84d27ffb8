// The shipped KR 6 R900 sixx robot file, loaded for the motion unit tests (no base offset).
// A loading error fails the test with the loader's message.
#pragma once

#include <string>

#include "hybridcell/safety/robot_model.hpp"

#include <CppUTest/TestHarness.h>

namespace hybridcell::test {

inline safety::RobotModel shipped_robot() {
  safety::RobotModel m;
  std::string err;
  if (!safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &m, &err)) {
    FAIL(err.c_str());
  }
  return m;
}

}  // namespace hybridcell::test
