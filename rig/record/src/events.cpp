#include "handrig/rig_record/events.hpp"

#include <charconv>
#include <cmath>
#include <cstring>

namespace handrig::rig_record {

std::string_view to_string(EventKind kind) {
  switch (kind) {
    case EventKind::info:
      return "info";
    case EventKind::state_change:
      return "state_change";
    case EventKind::fault:
      return "fault";
    case EventKind::emcy:
      return "emcy";
    case EventKind::fault_injected:
      return "fault_injected";
  }
  return "unknown";
}

namespace {

template <std::size_t N>
void copy_truncated(std::array<char, N>& to, std::string_view from) noexcept {
  const std::size_t n = from.size() < N - 1 ? from.size() : N - 1;  // keep a terminating zero
  std::memcpy(to.data(), from.data(), n);
  to[n] = '\0';
}

struct Out {
  char* cursor;
  char* end;
  bool ok{true};
  void put(std::string_view text) noexcept {
    if (!ok || static_cast<std::size_t>(end - cursor) < text.size()) {
      ok = false;
      return;
    }
    std::memcpy(cursor, text.data(), text.size());
    cursor += text.size();
  }
  void put_string(const char* text) noexcept {
    put("\"");
    for (const char* c = text; *c != '\0'; ++c) {
      const auto byte = static_cast<unsigned char>(*c);
      if (byte == '"') {
        put("\\\"");
      } else if (byte == '\\') {
        put("\\\\");
      } else if (byte < 0x20 || byte >= 0x7f) {
        // Control characters, and bytes outside ASCII (a truncation may have cut a UTF-8
        // sequence): escaped, so the line stays valid JSON.
        static constexpr char kHex[] = "0123456789abcdef";
        const char escaped[6] = {'\\', 'u', '0', '0', kHex[byte >> 4], kHex[byte & 15]};
        put(std::string_view(escaped, 6));
      } else {
        put(std::string_view(c, 1));
      }
    }
    put("\"");
  }
  template <typename T>
  void put_number(T value) noexcept {
    if (!ok) return;
    const std::to_chars_result result = std::to_chars(cursor, end, value);
    if (result.ec != std::errc{}) {
      ok = false;
      return;
    }
    cursor = result.ptr;
  }
};

}  // namespace

Event make_event(double time_s, EventKind kind, std::string_view source, std::string_view text,
                 std::uint32_t code, std::int16_t node) noexcept {
  Event event;
  event.time_s = time_s;
  event.kind = kind;
  copy_truncated(event.source, source);
  copy_truncated(event.text, text);
  event.code = code;
  event.node = node;
  return event;
}

std::size_t format_event(const Event& event, std::span<char> out) noexcept {
  Out o{out.data(), out.data() + out.size()};
  o.put("{\"t_s\":");
  if (std::isfinite(event.time_s)) {
    o.put_number(event.time_s);
  } else {
    o.put("null");  // JSON has no NaN
  }
  o.put(",\"kind\":\"");
  o.put(to_string(event.kind));
  o.put("\",\"source\":");
  std::array<char, 24> source = event.source;
  source.back() = '\0';  // a record filled by hand may lack its terminator
  o.put_string(source.data());
  if (event.node >= 0) {
    o.put(",\"node\":");
    o.put_number(static_cast<int>(event.node));
  }
  o.put(",\"code\":");
  o.put_number(event.code);
  o.put(",\"text\":");
  std::array<char, 104> text = event.text;
  text.back() = '\0';
  o.put_string(text.data());
  o.put("}\n");
  if (!o.ok) return 0;
  return static_cast<std::size_t>(o.cursor - out.data());
}

}  // namespace handrig::rig_record
