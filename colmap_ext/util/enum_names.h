// The names of an enum whose values an option chooses among: one table per
// enum, declared next to it (in the enum's namespace, so that argument-dependent
// lookup finds it) and used for everything that spells a value: parsing the
// command line and INI files, -h, the INI files written, error messages and logs.
//
//   enum class Loss { kCauchy, kHuber };
//   inline const auto& EnumNames(Loss) {
//     static constexpr EnumName<Loss> kNames[] = {{Loss::kCauchy, "cauchy"}, {Loss::kHuber, "huber"}};
//     return kNames;
//   }
//
// The option manager registers such a field with AddEnumOption (colmap_ext/controllers);
// the option structs themselves need only this header.
#pragma once

#include <string>
#include <type_traits>

#include "colmap_ext/util/logging.h"

namespace salientgs {

template <typename Enum>
struct EnumName {
  static_assert(std::is_enum_v<Enum>, "EnumName is for enums");
  Enum value;
  const char* name;
};

// The name of `value`; "" for a value the table lacks (only a cast makes one).
template <typename Enum>
const char* EnumToName(Enum value) {
  for (const EnumName<Enum>& e : EnumNames(Enum{})) {
    if (e.value == value) return e.name;
  }
  return "";
}

// Sets *value to the enumerator named `name` (exact, case-sensitive); false when none is.
template <typename Enum>
bool EnumFromName(const std::string& name, Enum* value) {
  for (const EnumName<Enum>& e : EnumNames(Enum{})) {
    if (name == e.name) {
      *value = e.value;
      return true;
    }
  }
  return false;
}

// True when `value` is one of the named enumerators.
template <typename Enum>
bool IsNamedEnum(Enum value) {
  for (const EnumName<Enum>& e : EnumNames(Enum{})) {
    if (e.value == value) return true;
  }
  return false;
}

// Every name in table order, e.g. "cauchy | huber | trivial".
template <typename Enum>
std::string EnumNameList(const char* separator = " | ") {
  std::string list;
  for (const EnumName<Enum>& e : EnumNames(Enum{})) {
    if (!list.empty()) list += separator;
    list += e.name;
  }
  return list;
}

}  // namespace salientgs

// For option structs' Check(): an enum field holds one of its named values.
#define CHECK_OPTION_ENUM(option)                                                               \
  CHECK_OPTION_IMPL(::salientgs::IsNamedEnum(option), #option,                                  \
                    "value " << static_cast<int>(option) << " is not one of "                   \
                             << ::salientgs::EnumNameList<std::decay_t<decltype(option)>>())
