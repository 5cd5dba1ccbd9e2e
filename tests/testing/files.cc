#include "tests/testing/files.h"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <system_error>

#include "gtest/gtest.h"

namespace orpose::testing {
namespace {

const std::filesystem::path& TempRoot() {
  static const auto* root = new std::filesystem::path(
      std::filesystem::path(::testing::TempDir()) / ("orpose_test_" + std::to_string(::getpid())));
  return *root;
}

class RemoveTempRoot : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(TempRoot(), ignored);
  }
};
const auto* const kRemoveTempRoot = ::testing::AddGlobalTestEnvironment(new RemoveTempRoot);

template <typename T>
std::string Npy(const char* descr, const std::vector<int64_t>& shape,
                const std::vector<T>& values) {
  std::string dims;
  for (size_t i = 0; i < shape.size(); ++i) dims += (i ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) dims += ",";
  std::string header = std::string("{'descr': '") + descr +
                       "', 'fortran_order': False, 'shape': (" + dims + "), }";
  // The magic, version, header length and header fill a multiple of 64 bytes, '\n' last.
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string bytes("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  return bytes;
}

}  // namespace

std::string TempPath(const std::string& name) {
  // Made on every call: a second --gtest_repeat round finds the folder removed.
  std::filesystem::create_directories(TempRoot());
  return (TempRoot() / name).string();
}

std::filesystem::path MakeTempDir(const std::string& name) {
  const std::filesystem::path dir = TempPath(name);
  std::filesystem::create_directories(dir);
  return dir;
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string WriteTempFile(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  WriteFile(path, text);
  return path;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string NpyImage(const std::vector<int64_t>& shape, const std::vector<double>& values) {
  return Npy("<f8", shape, values);
}

std::string NpyImage(const std::vector<int64_t>& shape, const std::vector<float>& values) {
  return Npy("<f4", shape, values);
}

}  // namespace orpose::testing
