// A line-numbered tokenizer over a text file held in memory, shared by the text readers
// (OBJ, OFF, ASCII PLY and STL). Tokens are views into the text; numbers are parsed with
// std::from_chars, so there is no stream or locale work per token.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "io/mesh_builder.h"

namespace patchwave::io {

class TextReader {
 public:
  // With `comments`, '#' starts a comment that runs to the end of its line (OBJ, OFF).
  TextReader(std::string_view text, std::string_view name, bool comments)
      : text_(text), name_(name), comments_(comments) {}

  size_t line() const { return line_; }            // line of the cursor
  size_t tokenLine() const { return tokenLine_; }  // line of the last token returned
  size_t offset() const { return pos_; }
  size_t remaining() const { return text_.size() - pos_; }
  bool atEnd() const { return pos_ >= text_.size(); }

  // The next token, crossing line ends and comments; false at the end of the text.
  bool token(std::string_view& tok) {
    const size_t n = text_.size();
    while (pos_ < n) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (isBlank(c)) {
        ++pos_;
      } else if (comments_ && c == '#') {
        skipComment();
      } else {
        break;
      }
    }
    if (pos_ >= n) return false;
    tok = scanToken();
    return true;
  }

  // The next token on the current line; false at the end of the line or at a comment.
  bool tokenOnLine(std::string_view& tok) {
    const size_t n = text_.size();
    while (pos_ < n && isBlank(text_[pos_])) ++pos_;
    if (pos_ >= n || text_[pos_] == '\n' || (comments_ && text_[pos_] == '#')) return false;
    tok = scanToken();
    return true;
  }

  // Moves past the end of the current line; false when no line follows.
  bool nextLine() {
    if (pos_ >= text_.size()) return false;
    const void* nl = std::memchr(text_.data() + pos_, '\n', text_.size() - pos_);
    if (!nl) {
      pos_ = text_.size();
      return false;
    }
    pos_ = static_cast<size_t>(static_cast<const char*>(nl) - text_.data()) + 1;
    ++line_;
    return pos_ < text_.size();
  }

  // "name: line <n>: message" at the cursor's line; at the end of the text, the last
  // line (not the empty one after a final newline).
  Status errorHere(std::string_view message) const {
    const bool pastLast = atEnd() && !text_.empty() && text_.back() == '\n' && line_ > 1;
    return errorAt(pastLast ? line_ - 1 : line_, message);
  }
  // "name: line <n>: message", at the line of the last token.
  Status error(std::string_view message) const { return errorAt(tokenLine_, message); }
  Status errorAt(size_t line, std::string_view message) const { return locatedError(name_, "line", line, message); }

 private:
  static bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

  void skipComment() {
    const void* nl = std::memchr(text_.data() + pos_, '\n', text_.size() - pos_);
    pos_ = nl ? static_cast<size_t>(static_cast<const char*>(nl) - text_.data()) : text_.size();
  }

  std::string_view scanToken() {
    const size_t start = pos_, n = text_.size();
    while (pos_ < n) {
      const char c = text_[pos_];
      if (c == '\n' || isBlank(c) || (comments_ && c == '#')) break;
      ++pos_;
    }
    tokenLine_ = line_;
    return text_.substr(start, pos_ - start);
  }

  std::string_view text_;
  std::string_view name_;
  bool comments_;
  size_t pos_ = 0;
  size_t line_ = 1;
  size_t tokenLine_ = 1;
};

// Whole-token number parsing. A leading '+' is accepted (std::from_chars refuses it);
// "nan" and "inf" parse, so that the caller can refuse them with a precise message.
// The token without one leading '+'; false when nothing (or "+-...") is left to parse.
inline bool numberSpan(std::string_view t, const char*& b, const char*& e) {
  b = t.data();
  e = b + t.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && *b == '-') return false;
  }
  return b != e;
}

inline bool parseDouble(std::string_view t, double& v) {
  const char *b, *e;
  if (!numberSpan(t, b, e)) return false;
  const auto r = std::from_chars(b, e, v, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == e;
}

template <class Int>
bool parseInteger(std::string_view t, Int& v) {
  const char *b, *e;
  if (!numberSpan(t, b, e)) return false;
  const auto r = std::from_chars(b, e, v, 10);
  return r.ec == std::errc() && r.ptr == e;
}

inline bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = char(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = char(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

}  // namespace patchwave::io
