#ifndef ORPOSE_TESTS_TESTING_FILES_H_
#define ORPOSE_TESTS_TESTING_FILES_H_

// Small files of the tests: paths in a temporary folder of the test process, text files and
// .npy images.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace orpose::testing {

// `name` in this process's temporary folder, ::testing::TempDir()/orpose_test_<pid> (made by
// the call, removed with everything in it when the tests end).
std::string TempPath(const std::string& name);

// TempPath(name) made as a folder, with its parents.
std::filesystem::path MakeTempDir(const std::string& name);

// Writes `text` to `path`, replacing the file.
void WriteFile(const std::string& path, const std::string& text);

// Writes `text` to TempPath(name) and returns that path.
std::string WriteTempFile(const std::string& name, const std::string& text);

// The file's content ("" when it cannot be read).
std::string ReadFile(const std::string& path);

// A version 1.0 .npy image as numpy writes it: `values` in C order, '<f8' for double and '<f4'
// for float, `shape` written as numpy writes it: "(2, 3)", "(1,)".
std::string NpyImage(const std::vector<int64_t>& shape, const std::vector<double>& values);
std::string NpyImage(const std::vector<int64_t>& shape, const std::vector<float>& values);

}  // namespace orpose::testing

#endif  // ORPOSE_TESTS_TESTING_FILES_H_
