#include "server/http/page_stream.hpp"

namespace traverse::server {

std::function<bool(std::string&)> page_body(std::string head,
                                            std::unique_ptr<db::FeatureCursor> cursor,
                                            AppendRow row, AppendTail tail) {
  struct Body {
    std::string head;
    std::unique_ptr<db::FeatureCursor> cursor;
    AppendRow row;
    AppendTail tail;
    bool done = false;
  };
  auto b = std::make_shared<Body>(
      Body{std::move(head), std::move(cursor), std::move(row), std::move(tail)});
  return [b](std::string& out) {
    out += b->head;
    b->head.clear();
    while (out.size() < kStreamPartBytes) {
      const db::FeatureRow* r = b->cursor->next();
      if (!r) {
        b->tail(out);
        b->done = true;
        break;
      }
      b->row(out, *r);
    }
    return !b->done;
  };
}

}  // namespace traverse::server
