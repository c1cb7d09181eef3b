#include "net/http_client.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace shearflow::net {
namespace {

namespace fs = std::filesystem;

// The message of the std::invalid_argument that `make` throws ("" if none).
template <class Make>
std::string refusal(Make make) {
  try {
    make();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

class HttpClientCaCertTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ =
        fs::temp_directory_path() / ("shearflow-http-client-test-" + std::to_string(::getpid()));
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  fs::path directory_;
};

TEST_F(HttpClientCaCertTest, AMissingCaFileIsRefusedNamingTheFlagAndTheFile) {
  const std::string missing = (directory_ / "missing-ca.pem").string();
  const std::string message = refusal([&] { HttpClient("https://127.0.0.1:1", "", missing); });
  EXPECT_NE(message.find("--ca-cert"), std::string::npos) << message;
  EXPECT_NE(message.find(missing), std::string::npos) << message;
}

TEST_F(HttpClientCaCertTest, ACaFileWithoutACertificateIsRefused) {
  const fs::path not_pem = directory_ / "notes.txt";
  std::ofstream(not_pem) << "not a certificate\n";
  const std::string message =
      refusal([&] { HttpClient("https://127.0.0.1:1", "", not_pem.string()); });
  EXPECT_NE(message.find("--ca-cert '" + not_pem.string() + "': holds no PEM certificate"),
            std::string::npos)
      << message;
}

TEST_F(HttpClientCaCertTest, ACaFileWithAPlainHttpUrlIsRefused) {
  const std::string message =
      refusal([&] { HttpClient("http://127.0.0.1:1", "", (directory_ / "ca.pem").string()); });
  EXPECT_NE(message.find("needs an https:// server URL"), std::string::npos) << message;
}

TEST_F(HttpClientCaCertTest, AnHttpsUrlWithoutACaFileUsesTheSystemStore) {
  EXPECT_NO_THROW(HttpClient("https://127.0.0.1:1"));
  EXPECT_EQ(refusal([] { HttpClient("ftp://127.0.0.1:1"); }),
            "server URL 'ftp://127.0.0.1:1' has scheme 'ftp'; use http or https");
}

}  // namespace
}  // namespace shearflow::net
