#pragma once
// A model family's registry: one array of entries, each {name as specs and reports write it, key (the engine's
// enum), the law's functions, what its spec section takes (the schema fragment)}. A family's names live in its
// entries only: spec readers take names() for one_of, reports write name_of(key), and the schema-parity test
// (tests/contract/registry_schema_test.cpp) checks that every schema enum of the family (its SchemaEnum list)
// holds exactly these names. Adding a model = one entry plus its law.
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace millkin {

// Where a family's names appear in api/schemas: the file and the JSON pointer of an enum (or of a oneOf whose
// branches each fix the name with "const" at branch_key).
struct SchemaEnum {
  std::string_view schema;      // file name in api/schemas
  std::string_view pointer;     // JSON pointer of the enum array, or of the oneOf array
  std::string_view branch_key;  // empty: an enum; else the property whose "const" names each oneOf branch
};

template <class Entry>
class Registry {
 public:
  using Key = decltype(Entry::key);
  constexpr explicit Registry(std::span<const Entry> entries) : entries_(entries) {}

  auto begin() const { return entries_.begin(); }
  auto end() const { return entries_.end(); }

  // constexpr, so a pair loop can pick a law from its entry at compile time (contact_kernel.hpp).
  constexpr const Entry* find(std::string_view name) const {
    for (const Entry& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }
  // The key of `name` into out; false (out untouched) for a name not in the registry.
  constexpr bool parse(std::string_view name, Key& out) const {
    const Entry* e = find(name);
    if (e) out = e->key;
    return e != nullptr;
  }
  constexpr const Entry& of(Key key) const {  // every key has its entry (the registry tests check it)
    for (const Entry& e : entries_)
      if (e.key == key) return e;
    throw std::logic_error("registry: a key without an entry");
  }
  std::string name_of(Key key) const { return std::string(of(key).name); }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const Entry& e : entries_) out.emplace_back(e.name);
    return out;
  }

 private:
  std::span<const Entry> entries_;
};

}  // namespace millkin
