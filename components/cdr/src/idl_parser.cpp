// A recursive-descent parser for the IDL subset documented in types.hpp.
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sa/common/error.hpp"
#include "store.hpp"

namespace sa::cdr {
namespace {

enum class Tok { ident, number, string, punct, end };

struct Token {
  Tok kind = Tok::end;
  std::string text;
  int line = 1;
  int col = 1;
};

// Splits IDL text into tokens; comments and preprocessor lines vanish here.
class Lexer {
 public:
  Lexer(std::string_view text, std::string_view origin) : text_(text), origin_(origin) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    for (;;) {
      skip_space_and_comments();
      Token t;
      t.line = line_;
      t.col = col_;
      if (pos_ >= text_.size()) {
        t.kind = Tok::end;
        out.push_back(t);
        return out;
      }
      const char c = text_[pos_];
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        t.kind = Tok::ident;
        while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_')) {
          t.text += text_[pos_];
          advance();
        }
      } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                 (c == '.' && pos_ + 1 < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])))) {
        // Numbers are lexed greedily (1.5e3, 0x1F, 10ULL); only integers are interpreted.
        t.kind = Tok::number;
        while (pos_ < text_.size()) {
          const char d = text_[pos_];
          const bool exp_sign = (d == '+' || d == '-') && !t.text.empty() &&
                                (t.text.back() == 'e' || t.text.back() == 'E') && t.text.find("0x") != 0;
          if (!(std::isalnum(static_cast<unsigned char>(d)) || d == '.' || exp_sign)) break;
          t.text += d;
          advance();
        }
      } else if (c == '"' || c == '\'') {
        t.kind = Tok::string;
        const char quote = c;
        advance();
        while (pos_ < text_.size() && text_[pos_] != quote) {
          if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) advance();
          if (text_[pos_] == '\n') fail(t, "unterminated string literal");
          t.text += text_[pos_];
          advance();
        }
        if (pos_ >= text_.size()) fail(t, "unterminated string literal");
        advance();
      } else {
        t.kind = Tok::punct;
        if (c == ':' && pos_ + 1 < text_.size() && text_[pos_ + 1] == ':') {
          t.text = "::";
          advance();
          advance();
        } else {
          t.text = std::string(1, c);
          advance();
        }
      }
      out.push_back(std::move(t));
    }
  }

 private:
  [[noreturn]] void fail(const Token& t, const std::string& what) const {
    throw sa::ConfigError(std::string(origin_) + ":" + std::to_string(t.line) + ":" + std::to_string(t.col) + ": " +
                          what);
  }

  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++pos_;
  }

  void skip_space_and_comments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (std::isspace(static_cast<unsigned char>(c))) {
        advance();
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        Token start;
        start.line = line_;
        start.col = col_;
        advance();
        advance();
        while (pos_ + 1 < text_.size() && !(text_[pos_] == '*' && text_[pos_ + 1] == '/')) advance();
        if (pos_ + 1 >= text_.size()) fail(start, "unterminated /* comment");
        advance();
        advance();
      } else if (c == '#' && at_line_start()) {
        // Preprocessor directive (#include, #pragma keylist, ...): not evaluated.
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
      } else {
        return;
      }
    }
  }

  bool at_line_start() const {
    for (size_t i = pos_; i > 0; --i) {
      const char p = text_[i - 1];
      if (p == '\n') return true;
      if (p != ' ' && p != '\t') return false;
    }
    return true;
  }

  std::string_view text_;
  std::string_view origin_;
  size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
};

struct Annotation {
  std::string name;
  std::vector<Token> args;  // tokens between the parentheses
  Token at;
};

constexpr int kMaxNesting = 64;  // type-spec and module nesting; guards the recursion

std::string fold_case(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// IDL 4.2 keywords (7.2.4), case-folded: an identifier may not match one in any case.
bool is_idl_keyword(std::string_view folded) {
  static const char* const kKeywords[] = {
      "abstract",  "any",       "alias",     "attribute", "bitfield",   "bitmask",     "bitset",    "boolean",
      "case",      "char",      "component", "connector", "const",      "consumes",    "context",   "custom",
      "default",   "double",    "exception", "emits",     "enum",       "eventtype",   "factory",   "false",
      "finder",    "fixed",     "float",     "getraises", "getter",     "home",        "import",    "in",
      "inout",     "interface", "local",     "long",      "manages",    "map",         "mirrorport", "module",
      "multiple",  "native",    "object",    "octet",     "oneway",     "out",         "primarykey", "private",
      "port",      "porttype",  "provides",  "public",    "publishes",  "raises",      "readonly",  "setraises",
      "setter",    "sequence",  "short",     "string",    "struct",     "supports",    "switch",    "true",
      "truncatable", "typedef", "typeid",    "typename",  "typeprefix", "unsigned",    "union",     "uses",
      "valuebase", "valuetype", "void",      "wchar",     "wstring",    "int8",        "uint8",     "int16",
      "int32",     "int64",     "uint16",    "uint32",    "uint64"};
  for (const char* k : kKeywords) {
    if (folded == k) return true;
  }
  return false;
}

class Parser {
 public:
  Parser(Schema::Store& store, std::vector<Token> tokens, std::string_view origin, Extensibility default_ext,
         bool idl4_identifiers)
      : s_(store), tokens_(std::move(tokens)), origin_(origin), default_ext_(default_ext), idl4_(idl4_identifiers) {}

  void run() {
    while (peek().kind != Tok::end) definition();
  }

 private:
  // ---- token helpers ----
  const Token& peek(size_t ahead = 0) const {
    const size_t i = std::min(pos_ + ahead, tokens_.size() - 1);
    return tokens_[i];
  }
  const Token& next() {
    const Token& t = peek();
    if (pos_ < tokens_.size() - 1) ++pos_;
    return t;
  }
  bool is_punct(const char* p, size_t ahead = 0) const {
    return peek(ahead).kind == Tok::punct && peek(ahead).text == p;
  }
  bool is_word(const char* w, size_t ahead = 0) const {
    return peek(ahead).kind == Tok::ident && peek(ahead).text == w;
  }
  bool accept_punct(const char* p) {
    if (!is_punct(p)) return false;
    next();
    return true;
  }
  bool accept_word(const char* w) {
    if (!is_word(w)) return false;
    next();
    return true;
  }
  void expect_punct(const char* p, const std::string& context) {
    if (!accept_punct(p)) fail(peek(), std::string("expected '") + p + "' " + context + ", found " + describe(peek()));
  }
  std::string identifier(const char* what) {
    const Token& t = peek();
    if (t.kind != Tok::ident) fail(t, std::string("expected ") + what + ", found " + describe(t));
    next();
    // IDL escaped identifiers: a leading underscore is not part of the name.
    return t.text[0] == '_' && t.text.size() > 1 ? t.text.substr(1) : t.text;
  }
  // The name a definition introduces. With IDL 4 rules, an unescaped keyword is refused.
  std::string defined_identifier(const char* what) {
    const Token t = peek();
    std::string name = identifier(what);
    if (idl4_ && t.text[0] != '_' && is_idl_keyword(fold_case(name))) {
      fail(t, "'" + name + "' is an IDL keyword (in any case); escape it as '_" + name + "'");
    }
    return name;
  }
  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Tok::end: return "end of input";
      case Tok::string: return "a string literal";
      default: return "'" + t.text + "'";
    }
  }
  [[noreturn]] void fail(const Token& t, const std::string& what) const {
    throw sa::ConfigError(std::string(origin_) + ":" + std::to_string(t.line) + ":" + std::to_string(t.col) + ": " +
                          what);
  }

  // ---- names ----
  std::string scoped(const std::string& name) const {
    std::string out;
    for (const auto& m : scope_) out += m + "::";
    return out + name;
  }

  struct NameRef {
    std::string text;  // as written
    bool absolute = false;
    Token at;
  };

  NameRef scoped_name() {
    NameRef r;
    r.at = peek();
    if (accept_punct("::")) r.absolute = true;
    r.text = identifier("a type name");
    while (is_punct("::")) {
      next();
      r.text += "::" + identifier("a name after '::'");
    }
    return r;
  }

  // Candidate scoped names for a reference, innermost scope first (IDL name lookup).
  std::vector<std::string> candidates(const NameRef& r) const {
    std::vector<std::string> out;
    if (r.absolute) return {r.text};
    for (size_t n = scope_.size() + 1; n-- > 0;) {
      std::string prefix;
      for (size_t i = 0; i < n; ++i) prefix += scope_[i] + "::";
      out.push_back(prefix + r.text);
    }
    return out;
  }

  const Type* resolve_type(const NameRef& r) const {
    for (const auto& c : candidates(r)) {
      if (auto it = s_.named.find(c); it != s_.named.end()) return it->second;
      if (auto it = s_.typedefs.find(c); it != s_.typedefs.end()) return it->second;
    }
    fail(r.at, "unknown type '" + r.text + "'" +
                   (s_.constants.count(r.text) ? " (it is a constant)" : " (types must be defined before use)"));
  }

  void define(const std::string& name, const Token& at, bool is_type = true) {
    if (auto it = s_.defined_at.find(name); it != s_.defined_at.end()) {
      fail(at, "redefinition of '" + name + "' (first defined at " + it->second + ")");
    }
    s_.defined_at[name] = std::string(origin_) + ":" + std::to_string(at.line);
    define_folded(name, at, is_type);
  }

  // ---- IDL 4 identifier rules (idl4_ only: recordings of older IDL must still parse) ----
  // Names that differ only in case collide (IDL 4.2 7.2.3).
  void define_folded(const std::string& name, const Token& at, bool is_type) {
    if (!idl4_) return;
    const auto [it, fresh] = folded_.try_emplace(fold_case(name), Folded{name, is_type});
    if (!fresh) fail(at, "'" + name + "' collides with '" + it->second.name + "' (IDL identifiers ignore case)");
  }

  // An unqualified name used in a struct enters the struct's scope (IDL 4.2 7.5.2), so no
  // member may have it: `Header header;` is an error.
  void note_use(const NameRef& r) {
    if (!idl4_ || !struct_ || r.absolute) return;
    const std::string first = r.text.substr(0, r.text.find("::"));
    const std::string f = fold_case(first);
    if (auto it = struct_->members.find(f); it != struct_->members.end()) {
      fail(r.at, "type name '" + first + "' collides with member '" + it->second + "' of struct '" + struct_->name +
                     "' (IDL identifiers ignore case)");
    }
    struct_->used.try_emplace(f, first);
  }

  void note_member(const Token& at, const std::string& member) {
    if (!idl4_) return;
    const std::string f = fold_case(member);
    const std::string what = "member '" + member + "' of struct '" + struct_->name + "' ";
    const std::string why = " (IDL identifiers ignore case)";
    if (f == struct_->folded_name) fail(at, what + "has the struct's name" + why);
    if (auto it = struct_->members.find(f); it != struct_->members.end()) {
      fail(at, what + "collides with member '" + it->second + "'" + why);
    }
    if (auto it = struct_->used.find(f); it != struct_->used.end()) {
      fail(at, what + "collides with the type name '" + it->second + "' it uses" + why);
    }
    // Stricter than IDL 4, as Fast DDS's fastddsgen checks: no member may be named like a type
    // defined before it in the enclosing module, whether the struct uses it or not.
    if (auto it = folded_.find(fold_case(scoped(member))); it != folded_.end() && it->second.is_type) {
      fail(at, what + "collides with type '" + it->second.name + "' of its module" + why + "; fastddsgen refuses it");
    }
    struct_->members.emplace(f, member);
  }

  // ---- constants ----
  int64_t integer_literal(const Token& t) const {
    std::string text = t.text;
    while (!text.empty() && (text.back() == 'u' || text.back() == 'U' || text.back() == 'l' || text.back() == 'L')) {
      text.pop_back();
    }
    if (text.empty()) fail(t, "expected an integer, found " + describe(t));
    int base = 10;
    size_t start = 0;
    if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
      base = 16;
      start = 2;
    } else if (text.size() > 1 && text[0] == '0') {
      base = 8;
      start = 1;
    }
    errno = 0;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(text.c_str() + start, &end, base);
    if (end == text.c_str() + start || *end != '\0' || errno == ERANGE || v > static_cast<unsigned long long>(INT64_MAX)) {
      fail(t, "expected an integer, found '" + t.text + "'");
    }
    return static_cast<int64_t>(v);
  }

  // A positive integer: a literal or the name of an integer const.
  int64_t const_expr() {
    const Token at = peek();
    bool negative = false;
    if (accept_punct("-")) negative = true;
    int64_t v = 0;
    if (peek().kind == Tok::number) {
      v = integer_literal(next());
    } else if (peek().kind == Tok::ident || is_punct("::")) {
      const NameRef r = scoped_name();
      bool found = false;
      for (const auto& c : candidates(r)) {
        if (auto it = s_.constants.find(c); it != s_.constants.end()) {
          v = it->second;
          found = true;
          break;
        }
      }
      if (!found) fail(r.at, "unknown integer constant '" + r.text + "'");
    } else {
      fail(at, "expected an integer, found " + describe(at));
    }
    if (is_punct("+") || is_punct("*") || is_punct("/") || is_punct("<") || is_punct("|")) {
      fail(peek(), "constant expressions are not supported; write the value");
    }
    return negative ? -v : v;
  }

  uint32_t bound_value(const char* what) {
    const Token at = peek();
    const int64_t v = const_expr();
    if (v <= 0 || v > 0x7fffffff) fail(at, std::string(what) + " must be a positive integer, got " + std::to_string(v));
    return static_cast<uint32_t>(v);
  }

  // ---- annotations ----
  std::vector<Annotation> annotations() {
    std::vector<Annotation> out;
    while (is_punct("@")) {
      Annotation a;
      a.at = next();
      a.name = identifier("an annotation name");
      while (accept_punct("::")) a.name = identifier("an annotation name");  // @::pkg::name -> name
      if (a.name == "annotation" && peek().kind == Tok::ident) {
        skip_annotation_declaration();
        continue;
      }
      if (accept_punct("(")) {
        int depth = 1;
        while (depth > 0) {
          const Token& t = next();
          if (t.kind == Tok::end) fail(a.at, "unterminated annotation arguments for @" + a.name);
          if (t.kind == Tok::punct && t.text == "(") ++depth;
          if (t.kind == Tok::punct && t.text == ")") --depth;
          if (depth > 0) a.args.push_back(t);
        }
      }
      out.push_back(std::move(a));
    }
    return out;
  }

  void skip_annotation_declaration() {
    identifier("an annotation name");
    expect_punct("{", "after @annotation name");
    int depth = 1;
    while (depth > 0) {
      const Token& t = next();
      if (t.kind == Tok::end) fail(t, "unterminated @annotation declaration");
      if (t.kind == Tok::punct && t.text == "{") ++depth;
      if (t.kind == Tok::punct && t.text == "}") --depth;
    }
    accept_punct(";");
  }

  static const Annotation* find_annotation(const std::vector<Annotation>& anns, std::string_view name) {
    for (const auto& a : anns) {
      if (a.name == name) return &a;
    }
    return nullptr;
  }

  static bool annotation_false(const Annotation& a) {
    return a.args.size() == 1 && (a.args[0].text == "FALSE" || a.args[0].text == "false");
  }

  Extensibility extensibility(const std::vector<Annotation>& anns) const {
    Extensibility e = default_ext_;
    for (const auto& a : anns) {
      std::string v = a.name;
      if (a.name == "extensibility") {
        if (a.args.size() != 1) fail(a.at, "@extensibility takes one of FINAL, APPENDABLE, MUTABLE");
        v = a.args[0].text;
        for (auto& c : v) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      }
      if (v == "final") e = Extensibility::final;
      else if (v == "appendable") e = Extensibility::appendable;
      else if (v == "mutable") e = Extensibility::mutable_;
      else if (a.name == "extensibility") fail(a.at, "@extensibility(" + a.args[0].text + "): expected FINAL, APPENDABLE or MUTABLE");
    }
    return e;
  }

  // ---- types ----
  Type* new_type(Kind k, std::string name) {
    auto t = std::make_unique<Type>();
    t->kind = k;
    t->name = std::move(name);
    Type* raw = t.get();
    s_.types.push_back(std::move(t));
    return raw;
  }

  const Type* primitive(Kind k) {
    const std::string name(to_string(k));
    if (auto it = s_.interned.find(name); it != s_.interned.end()) return it->second;
    const Type* t = new_type(k, name);
    s_.interned[name] = t;
    return t;
  }

  const Type* string_type(uint32_t bound) {
    const std::string name = bound ? "string<" + std::to_string(bound) + ">" : "string";
    if (auto it = s_.interned.find(name); it != s_.interned.end()) return it->second;
    Type* t = new_type(Kind::string, name);
    t->bound = bound;
    s_.interned[name] = t;
    return t;
  }

  const Type* sequence_type(const Type* element, uint32_t bound) {
    const std::string name =
        "sequence<" + element->name + (bound ? ", " + std::to_string(bound) : std::string()) + ">";
    if (auto it = s_.interned.find(name); it != s_.interned.end()) return it->second;
    Type* t = new_type(Kind::sequence, name);
    t->element = element;
    t->bound = bound;
    s_.interned[name] = t;
    return t;
  }

  // Spelling of an array: the element's base spelling, then all dimensions outermost first.
  static std::string array_name(const Type* element, uint32_t n) {
    const std::string& e = element->name;
    size_t split = e.size();
    if (element->kind == Kind::array) {
      int depth = 0;
      for (size_t i = 0; i < e.size(); ++i) {
        if (e[i] == '<') ++depth;
        if (e[i] == '>') --depth;
        if (e[i] == '[' && depth == 0) {
          split = i;
          break;
        }
      }
    }
    return e.substr(0, split) + "[" + std::to_string(n) + "]" + e.substr(split);
  }

  const Type* array_type(const Type* element, uint32_t n) {
    const std::string name = array_name(element, n);
    if (auto it = s_.interned.find(name); it != s_.interned.end()) return it->second;
    Type* t = new_type(Kind::array, name);
    t->element = element;
    t->bound = n;
    s_.interned[name] = t;
    return t;
  }

  const Type* type_spec(int depth) {
    const Token at = peek();
    if (depth > kMaxNesting) fail(at, "type nested too deeply");
    if (at.kind != Tok::ident && !is_punct("::")) fail(at, "expected a type, found " + describe(at));
    if (accept_word("sequence")) {
      expect_punct("<", "after 'sequence'");
      const Type* element = type_spec(depth + 1);
      uint32_t bound = 0;
      if (accept_punct(",")) bound = bound_value("a sequence bound");
      expect_punct(">", "to close 'sequence<'");
      return sequence_type(element, bound);
    }
    if (accept_word("string")) {
      uint32_t bound = 0;
      if (accept_punct("<")) {
        bound = bound_value("a string bound");
        expect_punct(">", "to close 'string<'");
      }
      return string_type(bound);
    }
    static const std::pair<const char*, Kind> kSimple[] = {
        {"boolean", Kind::boolean}, {"octet", Kind::octet},   {"char", Kind::char8},     {"int8", Kind::int8},
        {"uint8", Kind::uint8},     {"int16", Kind::int16},   {"uint16", Kind::uint16},  {"int32", Kind::int32},
        {"uint32", Kind::uint32},   {"int64", Kind::int64},   {"uint64", Kind::uint64},  {"float", Kind::float32},
        {"double", Kind::float64},  {"short", Kind::int16}};
    for (const auto& [word, kind] : kSimple) {
      if (accept_word(word)) return primitive(kind);
    }
    if (accept_word("long")) {
      if (accept_word("long")) return primitive(Kind::int64);
      if (is_word("double")) fail(at, "'long double' is not supported");
      return primitive(Kind::int32);
    }
    if (accept_word("unsigned")) {
      if (accept_word("short")) return primitive(Kind::uint16);
      if (accept_word("long")) return accept_word("long") ? primitive(Kind::uint64) : primitive(Kind::uint32);
      fail(peek(), "expected 'short' or 'long' after 'unsigned'");
    }
    for (const char* unsupported : {"wchar", "wstring", "fixed", "any", "map", "Object", "ValueBase"}) {
      if (is_word(unsupported)) fail(at, "'" + std::string(unsupported) + "' is not supported");
    }
    const NameRef r = scoped_name();
    note_use(r);
    return resolve_type(r);
  }

  // name ('[' N ']')* applied to `base`.
  std::pair<std::string, const Type*> declarator(const Type* base, const char* what) {
    const Token at = peek();
    std::string name = defined_identifier(what);
    std::vector<uint32_t> dims;
    while (accept_punct("[")) {
      dims.push_back(bound_value("an array size"));
      expect_punct("]", "after the array size");
    }
    const Type* t = base;
    for (size_t i = dims.size(); i-- > 0;) t = array_type(t, dims[i]);
    return {name, t};
  }

  // ---- definitions ----
  void definition() {
    const std::vector<Annotation> anns = annotations();
    const Token at = peek();
    if (accept_word("module")) {
      if (scope_.size() >= kMaxNesting) fail(at, "modules nested too deeply");
      scope_.push_back(defined_identifier("a module name"));
      expect_punct("{", "after the module name");
      while (!accept_punct("}")) {
        if (peek().kind == Tok::end) fail(at, "module '" + scope_.back() + "' is not closed");
        definition();
      }
      scope_.pop_back();
      expect_punct(";", "after module '}'");
      return;
    }
    if (accept_word("struct")) return struct_definition(anns, at);
    if (accept_word("enum")) return enum_definition(anns, at);
    if (accept_word("typedef")) return typedef_definition();
    if (accept_word("const")) return const_definition();
    for (const char* unsupported : {"union", "bitmask", "bitset", "exception", "interface", "valuetype", "native",
                                    "abstract", "local", "component", "home", "eventtype"}) {
      if (is_word(unsupported)) fail(at, "'" + std::string(unsupported) + "' definitions are not supported");
    }
    if (accept_punct(";")) return;  // stray semicolon
    fail(at, "expected a definition (module, struct, enum, typedef, const), found " + describe(at));
  }

  void struct_definition(const std::vector<Annotation>& anns, const Token& at) {
    const Token name_tok = peek();
    const std::string short_name = defined_identifier("a struct name");
    const std::string name = scoped(short_name);
    if (is_punct(";")) fail(name_tok, "forward declarations are not supported (struct '" + name + "')");
    const Type* base = nullptr;
    if (accept_punct(":")) {
      const NameRef r = scoped_name();
      base = resolve_type(r);
      if (base->kind != Kind::structure) fail(r.at, "base of struct '" + name + "' must be a struct");
    }
    expect_punct("{", "to open struct '" + name + "'");
    define(name, name_tok);
    Type* t = new_type(Kind::structure, name);
    t->extensibility = extensibility(anns);
    if (base) t->members = base->members;
    if (idl4_) {
      struct_.emplace(StructScope{name, fold_case(short_name), {}, {}});
      for (const auto& m : t->members) struct_->members.emplace(fold_case(m.name), m.name);
    }
    while (!accept_punct("}")) {
      if (peek().kind == Tok::end) fail(at, "struct '" + name + "' is not closed");
      const std::vector<Annotation> manns = annotations();
      if (const Annotation* a = find_annotation(manns, "optional"); a && !annotation_false(*a)) {
        fail(a->at, "@optional members are not supported");
      }
      if (const Annotation* a = find_annotation(manns, "external"); a && !annotation_false(*a)) {
        fail(a->at, "@external members are not supported");
      }
      const Annotation* key = find_annotation(manns, "key");
      const bool is_key = key && !annotation_false(*key);
      const Type* mtype = type_spec(0);
      do {
        const Token mt = peek();
        auto [mname, dtype] = declarator(mtype, "a member name");
        if (t->find_member(mname)) fail(mt, "duplicate member '" + mname + "' in struct '" + name + "'");
        note_member(mt, mname);
        t->members.push_back(Member{mname, dtype, is_key});
      } while (accept_punct(","));
      expect_punct(";", "after a member of struct '" + name + "'");
    }
    expect_punct(";", "after struct '" + name + "' '}'");
    struct_.reset();
    s_.named[name] = t;
  }

  void enum_definition(const std::vector<Annotation>& anns, const Token& at) {
    const Token name_tok = peek();
    const std::string name = scoped(defined_identifier("an enum name"));
    define(name, name_tok);
    Type* t = new_type(Kind::enumeration, name);
    if (const Annotation* bb = find_annotation(anns, "bit_bound")) {
      if (bb->args.size() != 1 || bb->args[0].kind != Tok::number) fail(bb->at, "@bit_bound takes one integer");
      const int64_t v = integer_literal(bb->args[0]);
      if (v < 1 || v > 32) fail(bb->at, "@bit_bound(" + std::to_string(v) + ") of an enum must be 1..32");
      t->bit_bound = static_cast<uint32_t>(v);
    }
    expect_punct("{", "to open enum '" + name + "'");
    int64_t next_value = 0;
    while (!accept_punct("}")) {
      if (peek().kind == Tok::end) fail(at, "enum '" + name + "' is not closed");
      const std::vector<Annotation> eanns = annotations();
      const Token et = peek();
      const std::string ename = defined_identifier("an enumerator");
      int64_t v = next_value;
      if (const Annotation* va = find_annotation(eanns, "value")) {
        if (va->args.empty()) fail(va->at, "@value takes an integer");
        const bool neg = va->args.size() == 2 && va->args[0].text == "-";
        v = integer_literal(va->args.back());
        if (neg) v = -v;
      }
      for (const auto& e : t->enumerators) {
        if (e.name == ename) fail(et, "duplicate enumerator '" + ename + "' in enum '" + name + "'");
      }
      t->enumerators.push_back(Enumerator{ename, v});
      // IDL enumerators live in the enclosing scope: usable as constants (array sizes rarely, but legal).
      s_.constants[scoped(ename)] = v;
      define_folded(scoped(ename), et, false);
      next_value = v + 1;
      if (!accept_punct(",")) {
        expect_punct("}", "after the last enumerator of '" + name + "'");
        break;
      }
    }
    if (t->enumerators.empty()) fail(name_tok, "enum '" + name + "' has no enumerators");
    expect_punct(";", "after enum '" + name + "' '}'");
    s_.named[name] = t;
  }

  void typedef_definition() {
    const Type* base = type_spec(0);
    do {
      const Token at = peek();
      auto [name, t] = declarator(base, "a typedef name");
      const std::string full = scoped(name);
      define(full, at);
      s_.typedefs[full] = t;
    } while (accept_punct(","));
    expect_punct(";", "after typedef");
  }

  void const_definition() {
    const Token type_tok = peek();
    const Type* t = type_spec(0);
    const Token name_tok = peek();
    const std::string name = scoped(defined_identifier("a constant name"));
    expect_punct("=", "after the constant name");
    const bool integral = t->is_primitive() && t->kind != Kind::float32 && t->kind != Kind::float64 &&
                          t->kind != Kind::boolean && t->kind != Kind::char8;
    if (integral) {
      const int64_t v = const_expr();
      define(name, name_tok, false);
      s_.constants[name] = v;
    } else {
      // Non-integer constants cannot size anything: skip their value.
      while (!is_punct(";")) {
        if (peek().kind == Tok::end) fail(type_tok, "unterminated const definition");
        next();
      }
    }
    expect_punct(";", "after the constant");
  }

  Schema::Store& s_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  std::string_view origin_;
  Extensibility default_ext_;
  std::vector<std::string> scope_;

  // IDL 4 identifier rules.
  struct Folded {
    std::string name;  // scoped, as written
    bool is_type = false;
  };
  struct StructScope {
    std::string name;                             // scoped
    std::string folded_name;                      // the struct's own identifier, case-folded
    std::map<std::string, std::string> members;   // case-folded -> as written
    std::map<std::string, std::string> used;      // unqualified names used, first component
  };
  bool idl4_ = false;
  std::map<std::string, Folded> folded_;          // module-level definitions by case-folded scoped name
  std::optional<StructScope> struct_;             // the struct being parsed (idl4_ only)
};

}  // namespace

void parse_idl(Schema::Store& store, std::string_view text, std::string_view origin,
               Extensibility default_extensibility, bool idl4_identifiers) {
  Lexer lexer(text, origin);
  Parser parser(store, lexer.run(), origin, default_extensibility, idl4_identifiers);
  parser.run();
}

}  // namespace sa::cdr
