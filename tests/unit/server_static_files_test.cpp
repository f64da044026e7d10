// The review page's files: paths that stay inside the web root, content types, no traversal.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "server/http/static_files.hpp"

namespace fs = std::filesystem;
using traverse::server::resolve_static_path;
using traverse::server::static_content_type;

namespace {

class StaticFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    base = fs::temp_directory_path() /
           ("traverse-static-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(base);
    root = base / "web-dist";
    fs::create_directories(root / "assets");
    std::ofstream(root / "index.html") << "<!doctype html>";
    std::ofstream(root / "assets" / "app-1a2b.js") << "export {}";
    std::ofstream(root / ".hidden") << "secret";
    std::ofstream(base / "outside.txt") << "outside";
    fs::create_symlink(base / "outside.txt", root / "link.txt");
  }
  void TearDown() override { fs::remove_all(base); }
  fs::path base, root;
};

TEST_F(StaticFiles, ServesFilesUnderTheRoot) {
  const auto js = resolve_static_path(root.string(), "/assets/app-1a2b.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(fs::path(*js).filename(), "app-1a2b.js");
  const auto index = resolve_static_path(root.string(), "/");
  ASSERT_TRUE(index);
  EXPECT_EQ(fs::path(*index).filename(), "index.html");
  EXPECT_TRUE(resolve_static_path(root.string(), "//assets/./app-1a2b.js"));
}

TEST_F(StaticFiles, RefusesWhatLeavesTheRoot) {
  EXPECT_FALSE(resolve_static_path(root.string(), "/../outside.txt"));
  EXPECT_FALSE(resolve_static_path(root.string(), "/assets/../../outside.txt"));
  EXPECT_FALSE(resolve_static_path(root.string(), "/..%2foutside.txt"));
  EXPECT_FALSE(resolve_static_path(root.string(), "/assets\\..\\..\\outside.txt"));
  EXPECT_FALSE(resolve_static_path(root.string(), std::string("/index.html\0x", 13)));
  EXPECT_FALSE(resolve_static_path(root.string(), "/link.txt"));  // a link pointing outside
  EXPECT_FALSE(resolve_static_path(root.string(), "/.hidden"));
  EXPECT_FALSE(resolve_static_path(root.string(), "/assets"));  // a directory, not a file
  EXPECT_FALSE(resolve_static_path(root.string(), "/missing.js"));
  EXPECT_FALSE(resolve_static_path(root.string(), "relative.js"));
  EXPECT_FALSE(resolve_static_path((base / "absent").string(), "/index.html"));
}

TEST(StaticContentType, ByExtension) {
  EXPECT_EQ(static_content_type("/x/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(static_content_type("app.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(static_content_type("style.css"), "text/css; charset=utf-8");
  EXPECT_EQ(static_content_type("icon.svg"), "image/svg+xml");
  EXPECT_EQ(static_content_type("blob.bin"), "application/octet-stream");
}

}  // namespace
