#include "mkpose/util/options.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "mkpose/util/error.h"

namespace mkpose {

namespace {
const char* TypeName(OptionRegistry::Type t) {
  switch (t) {
    case OptionRegistry::Type::kBool: return "bool";
    case OptionRegistry::Type::kInt: return "int";
    case OptionRegistry::Type::kDouble: return "real";
    case OptionRegistry::Type::kString: return "string";
  }
  return "?";
}
}  // namespace

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

void OptionRegistry::Add(const std::string& name, bool* field, const std::string& doc) {
  entries_.push_back({name, doc, Type::kBool, field, {}});
}
void OptionRegistry::Add(const std::string& name, int* field, const std::string& doc) {
  entries_.push_back({name, doc, Type::kInt, field, {}});
}
void OptionRegistry::Add(const std::string& name, double* field, const std::string& doc) {
  entries_.push_back({name, doc, Type::kDouble, field, {}});
}
void OptionRegistry::Add(const std::string& name, std::string* field, const std::string& doc,
                         std::vector<std::string> choices) {
  entries_.push_back({name, doc, Type::kString, field, std::move(choices)});
}

const OptionRegistry::Entry* OptionRegistry::Find(const std::string& name) const {
  for (const Entry& e : entries_)
    if (e.name == name) return &e;
  return nullptr;
}

bool OptionRegistry::Has(const std::string& name) const { return Find(name) != nullptr; }

std::string OptionRegistry::ValidNames() const {
  std::ostringstream s;
  for (const Entry& e : entries_) {
    s << "  " << e.name << " (" << TypeName(e.type) << ", now " << Get(e.name) << ")";
    if (!e.choices.empty()) {
      s << " one of";
      for (const auto& c : e.choices) s << ' ' << c;
    }
    s << ": " << e.doc << '\n';
  }
  return s.str();
}

void OptionRegistry::Set(const std::string& name, const std::string& value) {
  Entry* e = const_cast<Entry*>(Find(name));
  if (e == nullptr)
    throw OptionError("unknown option '" + name + "'; valid options are:\n" + ValidNames());
  e->set = true;
  const std::string bad = "option " + name + " = '" + value + "' is not a valid ";
  switch (e->type) {
    case Type::kBool:
      if (value == "true" || value == "1" || value == "on" || value == "yes") {
        *static_cast<bool*>(e->field) = true;
      } else if (value == "false" || value == "0" || value == "off" || value == "no") {
        *static_cast<bool*>(e->field) = false;
      } else {
        throw OptionError(bad + "bool (true or false; also 1/0, on/off, yes/no)");
      }
      break;
    case Type::kInt: {
      char* end = nullptr;
      errno = 0;
      long v = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || errno != 0 || v < INT32_MIN || v > INT32_MAX)
        throw OptionError(bad + "integer");
      *static_cast<int*>(e->field) = static_cast<int>(v);
      break;
    }
    case Type::kDouble: {
      char* end = nullptr;
      errno = 0;
      double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || errno != 0 || !std::isfinite(v))
        throw OptionError(bad + "finite real number");
      *static_cast<double*>(e->field) = v;
      break;
    }
    case Type::kString:
      if (!e->choices.empty()) {
        bool ok = false;
        for (const auto& c : e->choices) ok = ok || c == value;
        if (!ok) {
          std::string list;
          for (const auto& c : e->choices) list += " " + c;
          throw OptionError("option " + name + " = '" + value + "' must be one of:" + list);
        }
      }
      *static_cast<std::string*>(e->field) = value;
      break;
  }
}

void OptionRegistry::SetAssignment(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw OptionError("'" + assignment + "' is not of the form key=value");
  Set(assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::string OptionRegistry::Get(const std::string& name) const {
  const Entry* e = Find(name);
  if (e == nullptr) throw OptionError("unknown option '" + name + "'");
  switch (e->type) {
    case Type::kBool: return *static_cast<bool*>(e->field) ? "true" : "false";
    case Type::kInt: return std::to_string(*static_cast<int*>(e->field));
    case Type::kDouble: return FormatDouble(*static_cast<double*>(e->field));
    case Type::kString: return *static_cast<std::string*>(e->field);
  }
  return "";
}

std::string OptionRegistry::ToYaml() const {
  std::ostringstream s;
  for (const Entry& e : entries_) s << e.name << ": " << Get(e.name) << '\n';
  return s.str();
}

void OptionRegistry::AddCheck(std::function<bool(std::string*)> check) {
  checks_.push_back(std::move(check));
}

void OptionRegistry::CheckAll() const {
  for (const auto& check : checks_) {
    std::string why;
    if (!check(&why)) throw OptionError("invalid option: " + Qualified(why));
  }
}

std::string OptionRegistry::Qualified(const std::string& why) const {
  size_t end = 0;
  while (end < why.size() && (std::isalnum(static_cast<unsigned char>(why[end])) ||
                              why[end] == '_' || why[end] == '.'))
    ++end;
  const std::string field = why.substr(0, end);
  if (field.empty()) return why;
  auto prefix_of = [](const std::string& name) {
    return name.substr(0, name.rfind('.') + 1);
  };
  auto set_beside = [&](const Entry& e) {
    std::vector<const Entry*> set;
    for (const Entry& o : entries_)
      if (o.set && &o != &e && prefix_of(o.name) == prefix_of(e.name)) set.push_back(&o);
    return set;
  };
  // The entries the short name may be; then those the user set; then those
  // in a struct where the user set something.
  std::vector<const Entry*> all, set, near_set;
  for (const Entry& e : entries_) {
    if (e.name != field && !(e.name.size() > field.size() &&
                             e.name.compare(e.name.size() - field.size() - 1,
                                            std::string::npos, "." + field) == 0))
      continue;
    all.push_back(&e);
    if (e.set) set.push_back(&e);
    if (!set_beside(e).empty()) near_set.push_back(&e);
  }
  const Entry* pick = all.size() == 1        ? all[0]
                      : set.size() == 1      ? set[0]
                      : near_set.size() == 1 ? near_set[0]
                                             : nullptr;
  if (pick == nullptr) return why;
  std::string out = pick->name + why.substr(end);
  if (!pick->set) {
    std::string list;
    for (const Entry* o : set_beside(*pick))
      list += (list.empty() ? "" : ", ") + o->name + " = " + Get(o->name);
    if (!list.empty()) out += " (you set " + list + ")";
  }
  return out;
}

}  // namespace mkpose
