// The IDL parser against the project's own IDL file and against small texts whose type
// trees are known by construction.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sa/cdr/types.hpp"
#include "sa/common/error.hpp"

namespace {

using sa::cdr::Extensibility;
using sa::cdr::Kind;
using sa::cdr::Schema;
using sa::cdr::Type;

std::string project_idl() {
  const char* src = std::getenv("SA_SOURCE_DIR");
  std::ifstream in(std::string(src ? src : ".") + "/idl/sa_msgs.idl");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The error message of parsing `idl`, or "" if it parsed.
std::string parse_error(const std::string& idl) {
  try {
    Schema s(idl, "t.idl");
  } catch (const sa::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(IdlParser, ProjectIdlParsesWithEveryStructAndEnum) {
  const std::string text = project_idl();
  ASSERT_FALSE(text.empty()) << "SA_SOURCE_DIR/idl/sa_msgs.idl not readable";
  Schema s(text, "idl/sa_msgs.idl");
  // Count the definitions independently: every "struct X {" / "enum X {" in the text.
  size_t structs = 0, enums = 0;
  for (size_t p = text.find("struct "); p != std::string::npos; p = text.find("struct ", p + 1)) ++structs;
  for (size_t p = text.find("enum "); p != std::string::npos; p = text.find("enum ", p + 1)) ++enums;
  EXPECT_EQ(s.type_names().size(), structs + enums);
  for (const char* name : {"sa::msg::SampleHeader", "sa::msg::Wrench", "sa::msg::JointState",
                           "sa::msg::ComponentStatus", "sa::msg::SkillStatus", "sa::msg::ContactPhase",
                           "foxglove::CompressedImage", "foxglove::Time"}) {
    EXPECT_NE(s.find(name), nullptr) << name;
  }
}

TEST(IdlParser, WrenchTreeMatchesTheIdl) {
  Schema s(project_idl());
  const Type& w = s.get("sa::msg::Wrench");
  EXPECT_EQ(w.kind, Kind::structure);
  EXPECT_EQ(w.extensibility, Extensibility::final);
  ASSERT_EQ(w.members.size(), 3u);
  EXPECT_EQ(w.members[0].name, "header");
  EXPECT_EQ(w.members[0].type, s.find("sa::msg::SampleHeader")) << "resolved from inside module sa::msg";
  EXPECT_EQ(w.members[1].name, "force");
  EXPECT_EQ(w.members[1].type->kind, Kind::array);
  EXPECT_EQ(w.members[1].type->bound, 3u);
  EXPECT_EQ(w.members[1].type->element->kind, Kind::float64);
  EXPECT_EQ(w.members[1].type->name, "double[3]");
  const Type& h = s.get("::sa::msg::SampleHeader");
  EXPECT_EQ(h.members[0].type->kind, Kind::string);
  EXPECT_EQ(h.members[0].type->bound, 31u);
  EXPECT_EQ(h.members[1].type->kind, Kind::uint64);
  EXPECT_EQ(h.members[2].type->kind, Kind::int64);
}

TEST(IdlParser, ComponentStatusSequencesKeysAndEnums) {
  Schema s(project_idl());
  const Type& c = s.get("sa::msg::ComponentStatus");
  const auto* comp = c.find_member("component");
  ASSERT_NE(comp, nullptr);
  EXPECT_TRUE(comp->key);
  EXPECT_FALSE(c.find_member("type")->key);
  const Type* counters = c.find_member("counters")->type;
  EXPECT_EQ(counters->kind, Kind::sequence);
  EXPECT_EQ(counters->bound, 32u);
  EXPECT_EQ(counters->element, s.find("sa::msg::Counter"));
  const Type* writes = c.find_member("writes")->type;
  EXPECT_EQ(writes->element->kind, Kind::string);
  EXPECT_EQ(writes->element->bound, 63u);
  const Type* state = c.find_member("state")->type;
  ASSERT_EQ(state->kind, Kind::enumeration);
  ASSERT_EQ(state->enumerators.size(), 5u);
  EXPECT_EQ(state->enumerator_name(0), "STATE_UNCONFIGURED");
  EXPECT_EQ(state->enumerator_name(4), "STATE_ERROR");
  EXPECT_EQ(state->enumerator_name(5), "");
  // Image data: unbounded octet sequence.
  const Type* data = s.get("foxglove::CompressedImage").find_member("data")->type;
  EXPECT_EQ(data->kind, Kind::sequence);
  EXPECT_EQ(data->bound, 0u);
  EXPECT_EQ(data->element->kind, Kind::octet);
}

TEST(IdlParser, SubsetFeatures) {
  const char* idl = R"(
    #pragma once
    /* block
       comment */
    module a {
      const long N = 3;
      typedef double Vec[N];
      @bit_bound(8) enum Color { RED, @value(5) GREEN, BLUE };
      @appendable struct Base { octet id; };
      module b {
        struct Inner : Base { long long x; unsigned short y; unsigned long long z; short s; long l; };
        @extensibility(MUTABLE) struct M { char c; };
        struct Outer {
          Inner inner;                 // resolves a::b::Inner
          ::a::Color color;
          Vec v;
          float m[2][3];
          sequence<sequence<string<4>, 2> > nested;
          string a1, a2[2];
          @key @unit("N") int8 k;
        };
      };
      module b { struct Reopened { b::Outer o; }; };
    };
  )";
  Schema s(idl);
  const Type& inner = s.get("a::b::Inner");
  ASSERT_EQ(inner.members.size(), 6u) << "base members first";
  EXPECT_EQ(inner.members[0].name, "id");
  EXPECT_EQ(inner.members[1].type->kind, Kind::int64);
  EXPECT_EQ(inner.members[2].type->kind, Kind::uint16);
  EXPECT_EQ(inner.members[3].type->kind, Kind::uint64);
  EXPECT_EQ(inner.members[4].type->kind, Kind::int16);
  EXPECT_EQ(inner.members[5].type->kind, Kind::int32);
  EXPECT_EQ(inner.extensibility, Extensibility::final) << "default extensibility";
  EXPECT_EQ(s.get("a::Base").extensibility, Extensibility::appendable);
  EXPECT_EQ(s.get("a::b::M").extensibility, Extensibility::mutable_);
  const Type& color = s.get("a::Color");
  EXPECT_EQ(color.bit_bound, 8u);
  EXPECT_EQ(color.enumerators[1].value, 5);
  EXPECT_EQ(color.enumerators[2].value, 6) << "BLUE follows GREEN's @value";
  const Type& outer = s.get("a::b::Outer");
  EXPECT_EQ(outer.find_member("inner")->type, &inner);
  EXPECT_EQ(outer.find_member("color")->type, &color);
  const Type* v = outer.find_member("v")->type;
  EXPECT_EQ(v->kind, Kind::array);
  EXPECT_EQ(v->bound, 3u) << "size from const N through the typedef";
  const Type* m = outer.find_member("m")->type;
  EXPECT_EQ(m->bound, 2u);
  EXPECT_EQ(m->element->bound, 3u);
  EXPECT_EQ(m->element->element->kind, Kind::float32);
  EXPECT_EQ(m->name, "float[2][3]");
  const Type* nested = outer.find_member("nested")->type;
  EXPECT_EQ(nested->bound, 0u);
  EXPECT_EQ(nested->element->bound, 2u);
  EXPECT_EQ(nested->element->element->bound, 4u);
  EXPECT_EQ(outer.find_member("a1")->type->kind, Kind::string);
  EXPECT_EQ(outer.find_member("a2")->type->kind, Kind::array);
  EXPECT_TRUE(outer.find_member("k")->key);
  EXPECT_EQ(s.get("a::b::Reopened").members[0].type, &outer);
  EXPECT_NE(s.find("a::Vec"), nullptr) << "typedefs are found by name";
}

TEST(IdlParser, ErrorsNameLineColumnAndCause) {
  EXPECT_EQ(parse_error("module m {\n  struct S {\n    long x\n  };\n};"),
            "t.idl:4:3: expected ';' after a member of struct 'm::S', found '}'");
  EXPECT_NE(parse_error("struct S { Missing m; };").find("t.idl:1:12: unknown type 'Missing'"), std::string::npos);
  EXPECT_NE(parse_error("union U switch (long) { case 1: long a; };").find("'union' definitions are not supported"),
            std::string::npos);
  EXPECT_NE(parse_error("struct S { wstring w; };").find("'wstring' is not supported"), std::string::npos);
  EXPECT_NE(parse_error("struct S { @optional long a; };").find("@optional members are not supported"),
            std::string::npos);
  EXPECT_NE(parse_error("struct S;").find("forward declarations are not supported"), std::string::npos);
  EXPECT_NE(parse_error("struct S { long a; };\nstruct S { long b; };").find("redefinition of 'S' (first defined at t.idl:1)"),
            std::string::npos);
  EXPECT_NE(parse_error("struct S { long a; long a; };").find("duplicate member 'a'"), std::string::npos);
  EXPECT_NE(parse_error("struct S { string<0> s; };").find("a string bound must be a positive integer"),
            std::string::npos);
  EXPECT_NE(parse_error("struct S { long a[-2]; };").find("an array size must be a positive integer, got -2"),
            std::string::npos);
  EXPECT_NE(parse_error("module m { struct S { long a; };").find("module 'm' is not closed"), std::string::npos);
  EXPECT_NE(parse_error("struct S { long a; }; /* open").find("unterminated /* comment"), std::string::npos);
  EXPECT_NE(parse_error("struct S { Node n; };").find("types must be defined before use"), std::string::npos);
  std::string deep = "struct S { ";
  for (int i = 0; i < 200; ++i) deep += "sequence<";
  deep += "long";
  for (int i = 0; i < 200; ++i) deep += ">";
  deep += " x; };";
  EXPECT_NE(parse_error(deep).find("nested too deeply"), std::string::npos) << "no stack exhaustion";
}

// The error message of check_idl4_identifiers on `idl`, or "" if it passes.
std::string idl4_error(const std::string& idl) {
  try {
    sa::cdr::check_idl4_identifiers(idl, "t.idl");
  } catch (const sa::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(IdlParser, Idl4RulesRefuseKeywordsAsIdentifiers) {
  EXPECT_EQ(idl4_error("module m {\n  struct S { @key string<31> component; };\n};"),
            "t.idl:2:30: 'component' is an IDL keyword (in any case); escape it as '_component'");
  EXPECT_NE(idl4_error("struct S { long Boolean; };").find("'Boolean' is an IDL keyword"), std::string::npos);
  EXPECT_NE(idl4_error("module Module { struct S { long a; }; };").find("'Module' is an IDL keyword"),
            std::string::npos);
  EXPECT_NE(idl4_error("enum E { TRUE, NO };").find("'TRUE' is an IDL keyword"), std::string::npos);
  EXPECT_EQ(idl4_error("struct S { @key string<31> _component; long _x; };"), "") << "escaped identifiers";
  // The escape is not part of the name: generated code and type information say `component`.
  const Schema s("struct S { @key string<31> _component; };");
  ASSERT_NE(s.get("S").find_member("component"), nullptr);
  EXPECT_TRUE(s.get("S").find_member("component")->key);
}

TEST(IdlParser, Idl4RulesRefuseNamesThatDifferOnlyInCase) {
  EXPECT_EQ(idl4_error("module m {\n  struct Header { uint64 seq; };\n  struct S { Header header; };\n};"),
            "t.idl:3:21: member 'header' of struct 'm::S' collides with the type name 'Header' it uses "
            "(IDL identifiers ignore case)");
  EXPECT_NE(idl4_error("struct S { long x; double X; };").find("member 'X' of struct 'S' collides with member 'x'"),
            std::string::npos);
  EXPECT_NE(idl4_error("struct Bar { long bar; };").find("member 'bar' of struct 'Bar' has the struct's name"),
            std::string::npos);
  EXPECT_NE(idl4_error("struct A { long x; };\nstruct a { long y; };").find("t.idl:2:8: 'a' collides with 'A'"),
            std::string::npos);
  EXPECT_NE(idl4_error("enum E { RED };\nconst long red = 1;").find("'red' collides with 'RED'"), std::string::npos);
  // A name used unqualified enters the struct's scope, also from an outer module.
  EXPECT_NE(idl4_error("module o { struct Header { long s; }; module m { struct S { long header; Header h; }; }; };")
                .find("type name 'Header' collides with member 'header' of struct 'o::m::S'"),
            std::string::npos);
  // Qualified, only its first identifier enters the scope: IDL 4 accepts this.
  EXPECT_EQ(idl4_error("module m { module h { struct Header { long s; }; }; struct S { h::Header header; }; };"), "");
}

TEST(IdlParser, Idl4RulesAlsoRefuseWhatFastddsgenRefuses) {
  // fastddsgen 2.3 refuses a member named like a type defined before it in the same module,
  // used or not (IDL 4 allows it); a type of another module, or defined later, is fine.
  EXPECT_NE(idl4_error("module m { struct Foo { long x; }; struct Bar { long foo; }; };")
                .find("member 'foo' of struct 'm::Bar' collides with type 'm::Foo' of its module"),
            std::string::npos);
  EXPECT_EQ(idl4_error("module m { struct Bar { long foo; }; struct Foo { long x; }; };"), "");
  EXPECT_EQ(idl4_error("module m { struct Foo { long x; }; module n { struct Bar { long foo; }; }; };"), "");
  EXPECT_EQ(idl4_error("module m { enum E { A }; struct Bar { long a; }; };"), "") << "enumerators are not types";
}

TEST(IdlParser, DecodingKeepsAcceptingWhatIdl4Refuses) {
  // Recordings made with the project's IDL before it followed IDL 4 carry it as their schema.
  const char* old_style = R"(
    module sa { module msg {
      struct Header { string<31> source; uint64 seq; int64 stamp_ns; };
      struct ComponentStatus { Header header; @key string<31> component; long Boolean; };
    }; };
  )";
  EXPECT_NE(idl4_error(old_style), "");
  const Schema s(old_style);
  const Type& c = s.get("sa::msg::ComponentStatus");
  ASSERT_EQ(c.members.size(), 3u);
  EXPECT_EQ(c.members[0].type, s.find("sa::msg::Header"));
  EXPECT_EQ(c.members[1].name, "component");
}

TEST(IdlParser, FailedAddLeavesSchemaUnchanged) {
  Schema s("module m { struct A { long x; }; };");
  EXPECT_THROW(s.add("module m { struct B { long y; }; struct C { Nope z; }; };", "second.idl"), sa::ConfigError);
  EXPECT_EQ(s.find("m::B"), nullptr) << "B came from the failed text";
  ASSERT_NE(s.find("m::A"), nullptr);
  s.add("module m { struct B { A a; }; };");
  EXPECT_EQ(s.get("m::B").members[0].type, s.find("m::A"));
}

TEST(IdlParser, GetSuggestsNearNames) {
  Schema s(project_idl());
  try {
    s.get("sa::msg::Wrenc");
    FAIL() << "expected ConfigError";
  } catch (const sa::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("closest: sa::msg::Wrench"), std::string::npos) << e.what();
  }
}

TEST(IdlParser, RandomTextNeverCrashes) {
  // Garbage and truncations of real IDL either parse or throw ConfigError.
  const std::string text = project_idl();
  uint32_t seed = 12345;
  auto rnd = [&] { return seed = seed * 1664525u + 1013904223u; };
  for (int i = 0; i < 300; ++i) {
    std::string t = text.substr(0, rnd() % text.size());
    for (int k = 0; k < 5; ++k) {
      if (!t.empty()) t[rnd() % t.size()] = "{}<>[];:,@()x1 \"/*"[rnd() % 18];
    }
    try {
      Schema s(t);
    } catch (const sa::ConfigError&) {
    }
  }
  SUCCEED();
}

}  // namespace
