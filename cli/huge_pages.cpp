// Large blocks on transparent huge pages. A session's samples, the upload that carries them and
// the parser's copies are blocks of megabytes, written once from start to end. Backed by 4 KiB
// pages, each block costs a page fault every 4 KiB; on this project's virtual machines a fault
// has cost 7 µs, and parsing a 50 MB native session then spent more time in them (about 0.18
// of 0.26 s) than in reading numbers. The kernel backs a range with 2 MiB pages when asked
// (Debian's kernels: "madvise"), so every block of 2 MiB or more starts on a huge page's
// boundary and is advised so. The blocks still come from the C library's allocator and go back
// through free; smaller ones are malloc's as before.
//
// The sanitizer builds keep their own allocator, which checks every block.
#include <sys/mman.h>

#include <cstdlib>
#include <new>

#if !defined(__SANITIZE_ADDRESS__)

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

// A block of a huge page or more starts on a huge page's boundary, so that all its whole huge
// pages can be advised; the advice covers only those (the tail, if any, keeps small pages, and
// the block's neighbours are not ours to change). Below that size a block would gain nothing.
void* allocate(std::size_t n) {
  if (n < kHugePage) return std::malloc(n);
  void* block = nullptr;
  if (posix_memalign(&block, kHugePage, n) != 0) return nullptr;
  madvise(block, n & ~(kHugePage - 1), MADV_HUGEPAGE);
  return block;
}

}  // namespace

// The replaceable global allocation function ([new.delete.single]); the library's array and
// nothrow forms call it, and its default deallocation functions call free, which takes what
// malloc and posix_memalign give.
void* operator new(std::size_t n) {
  if (n == 0) n = 1;
  for (;;) {
    if (void* block = allocate(n)) return block;
    const std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

#endif
