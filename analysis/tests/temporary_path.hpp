#pragma once
// Unique scratch paths, so that tests discovered by CTest can run in parallel.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace granular_analysis::testing {

inline std::filesystem::path temporary_path(const std::string& name) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string suite = test != nullptr ? test->test_suite_name() : "suite";
  const std::string case_name = test != nullptr ? test->name() : "setup";
  return std::filesystem::path(::testing::TempDir()) /
         ("granular_analysis_" + suite + "_" + case_name + "_" + std::to_string(getpid()) + "_" +
          name);
}

}  // namespace granular_analysis::testing
