// The message of the exception a call throws ("" when it throws none): the tests compare error
// texts of the parsers and of the calibration exactly.
#pragma once

#include <exception>
#include <string>

namespace hybridcell::test {

template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace hybridcell::test
