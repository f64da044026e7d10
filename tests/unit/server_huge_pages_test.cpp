// The traverse executable's allocation policy (cli/huge_pages.cpp), linked into this test too: a
// block of a huge page or more starts on a huge page's boundary and its mapping is advised for
// huge pages (the "hg" flag of /proc/self/smaps).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

#if defined(__SANITIZE_ADDRESS__)

TEST(HugePages, LargeBlocksAreAlignedAndAdvised) {
  GTEST_SKIP() << "the sanitizer build keeps its own allocator (cli/huge_pages.cpp is off)";
}

#else

constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;

// The VmFlags of the mapping that holds address a.
std::string vm_flags_at(std::uintptr_t a) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= a && a < hi;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

TEST(HugePages, LargeBlocksAreAlignedAndAdvised) {
  if (!std::filesystem::exists("/sys/kernel/mm/transparent_hugepage/enabled"))
    GTEST_SKIP() << "this kernel has no transparent huge pages";
  // A session's column: 4 million samples of 8 bytes, as std::vector allocates it.
  std::vector<double> column(std::size_t{4} << 20, 1.0);
  const auto at = reinterpret_cast<std::uintptr_t>(column.data());
  EXPECT_EQ(at % kHugePage, 0u) << "a 32 MiB block should start on a huge page's boundary";
  const std::string flags = vm_flags_at(at);
  ASSERT_FALSE(flags.empty()) << "no mapping found for the block in /proc/self/smaps";
  EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;

  // new[] and the nothrow form go through the same function.
  const std::unique_ptr<char[]> raw(new (std::nothrow) char[8 * kHugePage]);
  ASSERT_NE(raw, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(raw.get()) % kHugePage, 0u);
}

#endif

}  // namespace
