#pragma once
// OMG IDL types as a tree, parsed from IDL text at run time (no code generation), so that
// tools can decode CDR of any type whose IDL they have: the project's embedded
// idl/sa_msgs.idl (sa::idl::idl_text()), or the `omgidl` schema of a recording.
//
// Supported IDL subset (what idl/sa_msgs.idl uses, plus a little):
//   module M { ... };                         nested, reopenable
//   @final / @appendable / @mutable / @extensibility(FINAL|APPENDABLE|MUTABLE) struct S [: Base] { ... };
//   enum E { A, @value(5) B, ... };           @bit_bound(8|16|32) on the enum
//   typedef T name[dims];                      aliases are resolved into their target
//   const <integer type> N = <integer>;       usable as a bound or array size
//   members: boolean octet char int8 uint8 int16 uint16 int32 uint32 int64 uint64 float double,
//            short, long, long long and their unsigned forms, string, string<N>,
//            sequence<T>, sequence<T, N>, T name[N][M]..., nested structs and enums
//   annotations: @key recorded; @id, @topic, @nested, @default, @unit, ... accepted and ignored
//   comments // and /* */; preprocessor lines (#...) are skipped
// Rejected with a precise message: unions, wchar/wstring, long double, fixed, any, maps,
// bitsets/bitmasks, @optional members, forward declarations, unresolved names.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace sa::cdr {

enum class Kind : uint8_t {
  boolean,
  octet,
  char8,
  int8,
  uint8,
  int16,
  uint16,
  int32,
  uint32,
  int64,
  uint64,
  float32,
  float64,
  string,
  enumeration,
  structure,
  sequence,
  array,
};

// XTypes extensibility of a struct. `final` and `appendable` decode; `mutable_` is
// recognised (so the IDL parses) but its data cannot be decoded.
enum class Extensibility : uint8_t { final, appendable, mutable_ };

struct Type;

struct Member {
  std::string name;
  const Type* type = nullptr;
  bool key = false;  // @key
};

struct Enumerator {
  std::string name;
  int64_t value = 0;
};

struct Type {
  Kind kind = Kind::int32;
  // Structs and enums: the scoped name without leading "::" ("sa::msg::Wrench").
  // Other kinds: the spelling in IDL terms ("double", "string<31>", "sequence<double, 4>", "double[7]").
  std::string name;
  // string / sequence: maximum length, 0 = unbounded; array: the number of elements.
  uint32_t bound = 0;
  const Type* element = nullptr;         // sequence / array element (arrays of arrays for [N][M])
  std::vector<Member> members;           // struct, base members first
  std::vector<Enumerator> enumerators;   // enum
  Extensibility extensibility = Extensibility::final;  // struct
  uint32_t bit_bound = 32;               // enum: @bit_bound

  bool is_primitive() const noexcept { return kind <= Kind::float64; }
  // Bytes of a primitive or an enum on the wire (XCDR1: enums are always 4); 0 for other kinds.
  size_t primitive_size() const noexcept;
  const Member* find_member(std::string_view member_name) const noexcept;
  // The enumerator's name, or empty if `value` is not one of them.
  std::string_view enumerator_name(int64_t value) const noexcept;
};

std::string_view to_string(Kind k) noexcept;

// Checks `idl` against the identifier rules of IDL 4 that Schema does not apply, so that
// recordings of older project IDL (`Header header;`, a member named `component`) still
// decode, and against fastddsgen's stricter form of one of them:
//   - a keyword in any case as an identifier, unless escaped (`_component`, IDL 4.2 7.2.4);
//   - two definitions in one scope whose names differ only in case (7.2.3);
//   - a member named like its struct, or like an unqualified name the struct uses
//     (`Header header;`: the use brings `Header` into the struct's scope, 7.5.2);
//   - a member named like a type defined before it in its module (Fast DDS's fastddsgen
//     refuses this; IDL 4 allows it).
// Parses the subset Schema parses. Throws sa::ConfigError "origin:line:col: why".
void check_idl4_identifiers(std::string_view idl, std::string_view origin = "<idl>");

// A set of types parsed from one or more IDL texts. Type pointers stay valid for the
// schema's lifetime (also across moves). Not copyable.
class Schema {
 public:
  Schema();
  // Parses `idl`; `origin` names the text in error messages ("idl/sa_msgs.idl").
  explicit Schema(std::string_view idl, std::string_view origin = "<idl>",
                  Extensibility default_extensibility = Extensibility::final);
  Schema(Schema&&) noexcept;
  Schema& operator=(Schema&&) noexcept;
  Schema(const Schema&) = delete;
  Schema& operator=(const Schema&) = delete;
  ~Schema();

  // Adds the definitions of another IDL text (may refer to types already added).
  // Structs without an extensibility annotation get `default_extensibility` (final, as the
  // project compiles its IDL with idlc DEFAULT_EXTENSIBILITY final; XTypes' own default
  // is appendable). Throws sa::ConfigError "origin:line:col: what was wrong"; on error the
  // schema keeps what it had before the call.
  void add(std::string_view idl, std::string_view origin = "<idl>",
           Extensibility default_extensibility = Extensibility::final);

  // A struct or enum by scoped name ("sa::msg::Wrench", "::sa::msg::Wrench"); nullptr if absent.
  const Type* find(std::string_view scoped_name) const noexcept;
  // As find(), but throws sa::ConfigError naming the closest known names.
  const Type& get(std::string_view scoped_name) const;
  // Scoped names of all structs and enums, sorted.
  std::vector<std::string> type_names() const;
  // Known names closest to `name` (edit distance on the scoped names), for "did you mean".
  std::vector<std::string> near_names(std::string_view name, size_t max = 3) const;

  // Internal: storage for the parser.
  struct Store;

 private:
  std::unique_ptr<Store> store_;
};

}  // namespace sa::cdr
