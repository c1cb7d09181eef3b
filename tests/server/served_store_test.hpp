#pragma once

// The fixture of the tests that talk to the real HTTP server: a store on a fresh
// database with a settable clock, served on a loopback port by a thread, with one-line
// helpers for the requests the tests make (each on its own connection, raw_http_client).

#include <gtest/gtest.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>

#include "http_api.hpp"
#include "progress_meter.hpp"
#include "raw_http_client.hpp"
#include "server_test_support.hpp"
#include "store.hpp"
#include "token_auth.hpp"

namespace shearflow::testing {

inline constexpr const char* kAdminToken = "admin-secret";
inline constexpr const char* kWorkerToken = "worker-secret";

class ServedStoreTest : public ::testing::Test {
 protected:
  // Opens the store and starts serving it; a fixture's SetUp calls it (or a test, when it
  // needs other options).
  void start(StoreOptions store_options = {30.0, 3},
             TokenAuth auth = TokenAuth(kAdminToken, kWorkerToken),
             HttpApiOptions api_options = {}) {
    store = std::make_unique<Store>(file.path(), store_options, clock.function());
    api = std::make_unique<HttpApi>(*store, meter, std::move(auth), std::move(api_options));
    port = api->bind("127.0.0.1", 0);
    server = std::thread([this] { api->serve(); });
  }
  void TearDown() override {
    if (!api) return;
    api->stop();
    server.join();
  }

  RawHttpReply get(const std::string& target) { return raw_http(port, "GET", target, "", ""); }
  // GET that expects 200 and returns the body as JSON.
  nlohmann::json get_json(const std::string& target) {
    const RawHttpReply reply = get(target);
    EXPECT_EQ(reply.status, 200) << target << ": " << reply.body;
    return reply.json_body();
  }
  RawHttpReply post(const std::string& target, const nlohmann::json& body,
                    const std::string& token) {
    return raw_http(port, "POST", target, body.dump(), bearer(token));
  }

  TempDatabase file;
  FakeClock clock;
  ProgressMeter meter;
  std::unique_ptr<Store> store;
  std::unique_ptr<HttpApi> api;
  std::thread server;
  int port = 0;
};

}  // namespace shearflow::testing
