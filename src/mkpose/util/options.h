// A registry of named options: every field of every options struct gets a
// dotted name ("cloud.voxel.leaf_size_m") so that `mkpose run --set` and
// `mkpose sweep --grid` can set it, and config.yml can list its effective value.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace mkpose {

class OptionRegistry {
 public:
  enum class Type { kBool, kInt, kDouble, kString };
  struct Entry {
    std::string name;
    std::string doc;
    Type type;
    void* field;
    std::vector<std::string> choices;  // non-empty: the only valid strings.
    bool set = false;                  // given a value by Set()
  };

  void Add(const std::string& name, bool* field, const std::string& doc);
  void Add(const std::string& name, int* field, const std::string& doc);
  void Add(const std::string& name, double* field, const std::string& doc);
  void Add(const std::string& name, std::string* field, const std::string& doc,
           std::vector<std::string> choices = {});

  // Sets one option from text. Throws OptionError naming the option and listing
  // the valid names (unknown name) or saying what the value must look like.
  void Set(const std::string& name, const std::string& value);
  // "key=value"; throws OptionError when there is no '='.
  void SetAssignment(const std::string& assignment);

  bool Has(const std::string& name) const;
  std::string Get(const std::string& name) const;  // current value as text
  const std::vector<Entry>& entries() const { return entries_; }
  std::string ValidNames() const;  // one "name (type): doc" per line

  // The effective values, one "name: value" line each, in registration order.
  std::string ToYaml() const;

  // Registers a checker that validates the structs after Set() calls;
  // CheckAll() throws OptionError with the first failure's message, its
  // field (a Check()'s short name, "leaf_size_m") given its dotted name
  // ("cloud.voxel.leaf_size_m") and, when the user did not set that field,
  // the options they set beside it (a rule between two fields names either).
  void AddCheck(std::function<bool(std::string*)> check);
  void CheckAll() const;

 private:
  const Entry* Find(const std::string& name) const;
  std::string Qualified(const std::string& why) const;
  std::vector<Entry> entries_;
  std::vector<std::function<bool(std::string*)>> checks_;
};

// Formats a double the same way on every run and machine (shortest form that
// round-trips, "%.17g" trimmed), for config files and tables.
std::string FormatDouble(double v);

}  // namespace mkpose
