#pragma once
// A fast whitespace tokenizer over an in-memory text buffer that knows the line number of every
// token (for error messages) and can stay within one line (for line-oriented formats).
// Numbers are parsed with std::from_chars, which is an order of magnitude faster than iostreams.
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>

namespace unfold::io::detail {

class Scanner {
 public:
  /// hash_comments: '#' starts a comment that runs to the end of the line.
  Scanner(std::string_view data, bool hash_comments)
      : p_(data.data()), end_(data.data() + data.size()), comments_(hash_comments) {}

  /// Next token anywhere after the current position (crossing line ends, blank lines, comments).
  bool next(std::string_view& tok) {
    for (;;) {
      if (p_ == end_) return false;
      const char c = *p_;
      if (c == '\n') {
        ++line_;
        ++p_;
      } else if (is_blank(c)) {
        ++p_;
      } else if (c == '#' && comments_) {
        skip_to_eol();
      } else {
        break;
      }
    }
    take(tok);
    return true;
  }

  /// Next token on the current line only; false (position kept at the line end) when the line
  /// has no more tokens.
  bool next_on_line(std::string_view& tok) {
    for (;;) {
      if (p_ == end_) return false;
      const char c = *p_;
      if (c == '\n') return false;
      if (is_blank(c)) {
        ++p_;
      } else if (c == '#' && comments_) {
        skip_to_eol();
        return false;
      } else {
        break;
      }
    }
    take(tok);
    return true;
  }

  /// next_on_line for formats whose statements continue after a backslash that ends a line (OBJ):
  /// such a backslash, alone or at the end of a token, is dropped and reading goes on on the next
  /// line. A backslash elsewhere is part of its token.
  bool next_on_continued_line(std::string_view& tok) {
    for (;;) {
      if (!next_on_line(tok)) return false;
      if (tok.back() != '\\' || !rest_of_line_is_blank()) return true;
      tok.remove_suffix(1);
      skip_line();  // on to the continuation
      if (!tok.empty()) return true;
    }
  }

  /// Drops the rest of the current line (including its line end).
  void skip_line() {
    skip_to_eol();
    if (p_ != end_) {
      ++p_;
      ++line_;
    }
  }

  /// Line of the token returned last (1-based).
  int line() const { return tok_line_; }
  /// Line at the current position (e.g. where the file ended).
  int current_line() const { return line_; }
  const char* position() const { return p_; }
  /// True when no token is left anywhere after the current position (the file ends here).
  bool at_end() {
    std::string_view tok;
    const char* save = p_;
    const int save_line = line_, save_tok = tok_line_;
    const bool more = next(tok);
    p_ = save;
    line_ = save_line;
    tok_line_ = save_tok;
    return !more;
  }

 private:
  static bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
  // Whether only blanks (or a comment) follow on the current line; moves nothing.
  bool rest_of_line_is_blank() const {
    for (const char* q = p_; q != end_ && *q != '\n'; ++q) {
      if (*q == '#' && comments_) return true;
      if (!is_blank(*q)) return false;
    }
    return true;
  }
  void skip_to_eol() {
    while (p_ != end_ && *p_ != '\n') ++p_;
  }
  void take(std::string_view& tok) {
    const char* b = p_;
    while (p_ != end_) {
      const char c = *p_;
      if (c == '\n' || is_blank(c) || (c == '#' && comments_)) break;
      ++p_;
    }
    tok = std::string_view(b, static_cast<std::size_t>(p_ - b));
    tok_line_ = line_;
  }

  const char* p_;
  const char* end_;
  bool comments_;
  int line_ = 1;
  int tok_line_ = 1;
};

/// Parses the whole token as a double ("+" sign, nan, inf, exponents accepted); false when it is
/// not a number. Overflow gives +-inf, underflow gives 0 or a denormal (as strtod does).
inline bool parse_double(std::string_view tok, double& x) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  auto [ptr, ec] = std::from_chars(b, e, x);
  if (ptr != e) return false;
  if (ec == std::errc::result_out_of_range) {
    const std::string s(b, e);
    x = std::strtod(s.c_str(), nullptr);
    return true;
  }
  return ec == std::errc();
}

/// Parses the whole token as a (possibly signed) decimal integer.
inline bool parse_int(std::string_view tok, long long& v) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  auto [ptr, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && ptr == e;
}

/// "'tok'" shortened for error messages.
inline std::string quote(std::string_view tok) {
  std::string s(tok.substr(0, 40));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return "'" + s + (tok.size() > 40 ? "...'" : "'");
}

}  // namespace unfold::io::detail
