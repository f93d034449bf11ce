#pragma once
// Binding of a plain settings struct (CycleConfig, ControllerSettings, LoopbackSettings) as a
// Python class: one checked read/write property per field, a constructor taking the fields as
// keyword arguments (an unknown keyword is a vfix.Error listing the allowed ones), and a repr.

#include <algorithm>
#include <string>
#include <vector>

#include "convert.hpp"

namespace vfix::python {

template <class T>
class SettingsClass {
 public:
  SettingsClass(py::module_& m, const char* name, const char* doc) : cls_(m, name, doc), name_(name) {}

  SettingsClass& real(const char* field, double T::*member, const char* doc) {
    const std::string who = name_ + "." + field;
    return custom(
        field, [member](const T& t) { return t.*member; },
        [member, who](T& t, py::handle v) { t.*member = to_double(v, who); }, doc);
  }
  SettingsClass& integer(const char* field, int T::*member, const char* doc) {
    const std::string who = name_ + "." + field;
    return custom(
        field, [member](const T& t) { return t.*member; },
        [member, who](T& t, py::handle v) { t.*member = to_int(v, who); }, doc);
  }
  SettingsClass& boolean(const char* field, bool T::*member, const char* doc) {
    const std::string who = name_ + "." + field;
    return custom(
        field, [member](const T& t) { return t.*member; },
        [member, who](T& t, py::handle v) { t.*member = to_bool(v, who); }, doc);
  }
  SettingsClass& vec3(const char* field, Vec3 T::*member, const char* doc) {
    const std::string who = name_ + "." + field;
    return custom(
        field, [member](const T& t) { return Vec3(t.*member); },
        [member, who](T& t, py::handle v) { t.*member = to_vec3(v, who); }, doc);
  }
  template <class Get, class Set>
  SettingsClass& custom(const char* field, Get get, Set set, const char* doc) {
    cls_.def_property(field, get, set, doc);
    fields_.emplace_back(field);
    return *this;
  }

  /// Defines __init__(**fields) and __repr__; call after the last field.
  py::class_<T>& finish() {
    const std::string name = name_;
    const std::vector<std::string> fields = fields_;
    cls_.def(py::init([name, fields](const py::kwargs& kw) {
      T value;
      py::object view = py::cast(&value, py::return_value_policy::reference);
      for (const auto& [key, v] : kw) {
        const std::string k = py::str(key).cast<std::string>();
        if (std::find(fields.begin(), fields.end(), k) == fields.end()) fail(unknown(name, k, fields));
        view.attr(key) = v;
      }
      return value;
    }));
    cls_.def("__repr__", [name, fields](py::object self) {
      std::string s = name + "(";
      for (std::size_t i = 0; i < fields.size(); ++i)
        s += (i ? ", " : "") + fields[i] + "=" + py::repr(self.attr(fields[i].c_str())).cast<std::string>();
      return s + ")";
    });
    cls_.def_property_readonly_static(
        "fields", [fields](py::object) { return fields; }, "the field names");
    return cls_;
  }

 private:
  static std::string unknown(const std::string& name, const std::string& key, const std::vector<std::string>& fields) {
    std::string allowed;
    for (const std::string& f : fields) allowed += (allowed.empty() ? "" : ", ") + f;
    return name + ": unknown keyword '" + key + "' (allowed: " + allowed + ")";
  }

  py::class_<T> cls_;
  std::string name_;
  std::vector<std::string> fields_;
};

}  // namespace vfix::python
