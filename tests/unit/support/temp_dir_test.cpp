// tests/unit/support/temp_dir_test.cpp — the tests' scratch directory helper: unique, under $TMPDIR, gone with all it holds after its scope.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

TEST(TestSupportTempDir, UniqueDirectoriesUnderTheTempDir) {
  const hc::test::TempDir a("hc_tempdir_test_"), b("hc_tempdir_test_");
  EXPECT_NE(a.path(), b.path());
  for (const auto* t : {&a, &b}) {
    EXPECT_TRUE(fs::is_directory(t->path())) << t->path();
    EXPECT_EQ(fs::path(t->path()).parent_path(), fs::temp_directory_path()) << t->path();
    EXPECT_EQ(fs::path(t->path()).filename().string().rfind("hc_tempdir_test_", 0), 0u) << t->path();
    EXPECT_TRUE(fs::is_empty(t->path()));
  }
  EXPECT_EQ(a.file("x.png"), a.path() + "/x.png");
}

// What a test leaves in it (files, subdirectories, a dangling symlink) goes with it, also when the
// test returns early; a symlink's target outside is not followed.
TEST(TestSupportTempDir, RemovedWithEverythingInItWhenItGoesOutOfScope) {
  const hc::test::TempDir outside("hc_tempdir_test_");
  const std::string kept = outside.file("kept.txt");
  std::FILE* f = std::fopen(kept.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fclose(f);
  std::string path;
  auto fill_and_return_early = [&] {
    const hc::test::TempDir t("hc_tempdir_test_");
    path = t.path();
    fs::create_directories(t.file("a/b/c"));
    std::FILE* g = std::fopen(t.file("a/b/c/d.bin").c_str(), "w");
    if (g == nullptr) return;
    std::fputs("data", g);
    std::fclose(g);
    fs::create_symlink(kept, t.file("link"));
    fs::create_symlink(t.file("nowhere"), t.file("dangling"));
    ASSERT_TRUE(fs::exists(t.file("a/b/c/d.bin")));
    return;  // as an ASSERT that fails returns
  };
  fill_and_return_early();
  ASSERT_FALSE(path.empty());
  EXPECT_FALSE(fs::exists(fs::symlink_status(path))) << path;
  EXPECT_TRUE(fs::exists(kept)) << "the link was followed";
}

TEST(TestSupportTempDir, RemoveNowIsIdempotentAndTheDestructorThenDoesNothing) {
  std::optional<hc::test::TempDir> t;
  t.emplace("hc_tempdir_test_");
  const std::string path = t->path();
  fs::create_directories(t->file("sub"));
  EXPECT_TRUE(t->remove());
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(t->remove());
  fs::create_directories(path);  // another owner's now: not the TempDir's to remove any more
  t.reset();
  EXPECT_TRUE(fs::is_directory(path));
  fs::remove(path);
}

// $TMPDIR is honoured (as by Python's tempfile and mktemp in the integration tests), and a
// directory that cannot be made fails loudly instead of falling back to the temp dir itself.
TEST(TestSupportTempDir, HonoursTmpdirAndThrowsWhenItCannotMakeOne) {
  const hc::test::TempDir root("hc_tempdir_test_");
  const char* old = std::getenv("TMPDIR");
  const std::optional<std::string> saved = old ? std::optional<std::string>(old) : std::nullopt;
  ::setenv("TMPDIR", root.path().c_str(), 1);
  std::string inner;
  {
    const hc::test::TempDir t("hc_tempdir_test_");
    inner = t.path();
    EXPECT_EQ(fs::path(inner).parent_path(), fs::path(root.path()));
  }
  EXPECT_FALSE(fs::exists(inner));
  EXPECT_THROW(hc::test::TempDir("no/such/dir/hc_tempdir_test_"), std::system_error);
  if (saved) {
    ::setenv("TMPDIR", saved->c_str(), 1);
  } else {
    ::unsetenv("TMPDIR");
  }
  EXPECT_TRUE(fs::is_empty(root.path()));
}

}  // namespace
