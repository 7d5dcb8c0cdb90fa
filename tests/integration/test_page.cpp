// The page of the real edwardsd (GET /, /ui/...; server/README.md, "Page"): every file of
// server/ui/ is served from the binary, byte for byte, with its type and caching headers.
// tests/browser/page_test.py loads it in Chromium.
#include <gtest/gtest.h>
#include <httplib.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "server_process.h"
#include "tests/unit/temp_dir.h"

namespace edwards {
namespace {

using nlohmann::json;
using test_support::ServerProcess;
using test_support::TempDir;

const std::filesystem::path kUiDir = EDWARDS_SOURCE_DIR "/server/ui";

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// The Content-Type each extension must be served with (independent of embed_ui.cmake's table).
const std::map<std::string, std::string> kTypes = {{".html", "text/html; charset=utf-8"},
                                                   {".js", "text/javascript; charset=utf-8"},
                                                   {".css", "text/css; charset=utf-8"},
                                                   {".txt", "text/plain; charset=utf-8"},
                                                   {".svg", "image/svg+xml"},
                                                   {".png", "image/png"}};

class PageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<ServerProcess>(
        dir_.file("server.sqlite"), dir_.file("server.log"),
        std::vector<std::string>{"--http", "127.0.0.1:0", "--workers", "1"});
    const std::string& a = server_->http_address();
    const auto colon = a.rfind(':');
    client_ = std::make_unique<httplib::Client>(a.substr(0, colon), std::stoi(a.substr(colon + 1)));
    client_->set_read_timeout(30);
  }

  static void expect_not_found(const httplib::Result& r) {
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    const json doc = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(doc.contains("error")) << r->body;
    EXPECT_EQ(doc["error"]["status"], "NOT_FOUND");
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(PageTest, EveryFileOfServerUiIsServedAsItIsWithItsType) {
  int served = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kUiDir)) {
    if (!entry.is_regular_file() || entry.path().extension() == ".md") continue;
    const std::string rel = std::filesystem::relative(entry.path(), kUiDir).generic_string();
    SCOPED_TRACE(rel);
    const auto type = kTypes.find(entry.path().extension().string());
    ASSERT_NE(type, kTypes.end()) << "no expected type for this file";
    const auto r = client_->Get(("/ui/" + rel).c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), type->second);
    EXPECT_EQ(r->body, file_bytes(entry.path()));
    EXPECT_EQ(r->get_header_value("Cache-Control"), "no-cache");
    EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff");
    EXPECT_TRUE(std::regex_match(r->get_header_value("ETag"), std::regex(R"("[0-9a-f]{20}")")))
        << r->get_header_value("ETag");
    ++served;
  }
  EXPECT_GE(served, 5);  // index.html, app.js, style.css and uPlot's script, style, licence
}

TEST_F(PageTest, ThePageIsAtTheRootAndUnderUi) {
  const std::string index = file_bytes(kUiDir / "index.html");
  for (const char* path : {"/", "/ui/", "/ui/index.html"}) {
    SCOPED_TRACE(path);
    const auto r = client_->Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
    EXPECT_EQ(r->body, index);
    // Nothing from elsewhere: the page's own files only.
    const std::string policy = r->get_header_value("Content-Security-Policy");
    EXPECT_NE(policy.find("default-src 'none'"), std::string::npos) << policy;
    EXPECT_NE(policy.find("script-src 'self'"), std::string::npos) << policy;
    EXPECT_NE(policy.find("connect-src 'self'"), std::string::npos) << policy;
  }
  // Every file the page names is served.
  const std::regex link(R"re((?:src|href)="(/ui/[^"]+)")re");
  int links = 0;
  for (auto it = std::sregex_iterator(index.begin(), index.end(), link);
       it != std::sregex_iterator(); ++it) {
    const std::string target = (*it)[1];
    const auto r = client_->Get(target.c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << target;
    ++links;
  }
  EXPECT_GE(links, 5);
  // No address outside the server in the page or its script.
  for (const char* file : {"index.html", "app.js", "style.css"}) {
    const std::string text = file_bytes(kUiDir / file);
    EXPECT_EQ(text.find("//cdn"), std::string::npos) << file;
    EXPECT_EQ(std::regex_search(text, std::regex(R"re((src|href)="https?:)re")), false) << file;
  }
}

TEST_F(PageTest, AnUnchangedFileIsNotModifiedAndHeadHasNoBody) {
  const auto first = client_->Get("/ui/app.js");
  ASSERT_TRUE(first);
  const std::string etag = first->get_header_value("ETag");
  ASSERT_FALSE(etag.empty());
  const auto again = client_->Get("/ui/app.js", {{"If-None-Match", etag}});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
  EXPECT_EQ(again->body, "");
  EXPECT_EQ(again->get_header_value("ETag"), etag);
  const auto other = client_->Get("/ui/app.js", {{"If-None-Match", "\"0123\""}});
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 200);
  EXPECT_EQ(other->body, first->body);
  // Each file has its own tag.
  EXPECT_NE(client_->Get("/ui/style.css")->get_header_value("ETag"), etag);

  const auto head = client_->Head("/");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
  EXPECT_EQ(head->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(head->body, "");
}

TEST_F(PageTest, UnknownFilesAreNotFound) {
  expect_not_found(client_->Get("/ui/unknown"));
  expect_not_found(client_->Get("/ui/vendor/README.md"));  // notes are not compiled in
  expect_not_found(client_->Get("/ui/app.js/"));
  expect_not_found(client_->Get("/ui/../CMakeLists.txt"));
  expect_not_found(client_->Get("/ui"));
  expect_not_found(client_->Get("/index.html"));
  // The page is read-only: no method but GET and HEAD.
  expect_not_found(client_->Post("/", "x", "text/plain"));
  expect_not_found(client_->Post("/ui/app.js", "x", "text/plain"));
  expect_not_found(client_->Delete("/ui/app.js"));
}

}  // namespace
}  // namespace edwards
