// C++ structs as Python records with named fields. A struct's fields are named once, in a
// table beside its binding; the struct itself gives their types and defaults. From the
// table each bound struct gets a property per field, a keyword constructor (a field not
// given keeps its C++ default), `T.fields` (the names, in the table's order) and
// `T.dtype`, a numpy structured dtype: set_materials and set_lights take a list of the
// records or an array of that dtype (the fast way for many: one column a field).
#pragma once
#include <string>
#include <variant>
#include <vector>

#include "bindings/convert.h"

namespace rt::bind {

template <class T>
struct Field {
    const char* name;
    std::variant<Vec3 T::*, double T::*, int T::*, bool T::*> member;
    const char* doc;
};

template <class T>
using Fields = std::vector<Field<T>>;

template <class T>
py::object get_field(const T& t, const Field<T>& f) {
    return std::visit(
        [&](auto m) -> py::object {
            const auto& v = t.*m;
            if constexpr (std::is_same_v<std::decay_t<decltype(v)>, Vec3>)
                return py::make_tuple(v.x, v.y, v.z);
            else
                return py::cast(v);
        },
        f.member);
}

template <class T>
void set_field(T& t, const Field<T>& f, py::handle value) {
    std::visit(
        [&](auto m) {
            auto& v = t.*m;
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, Vec3>) {
                v = vec3(value.cast<std::vector<double>>(), f.name);
            } else if constexpr (std::is_same_v<V, bool>) {
                if (!py::isinstance<py::bool_>(value) && !py::isinstance<py::int_>(value))
                    throw py::type_error(std::string(f.name) + ": true or false expected");
                v = value.cast<bool>();
            } else {
                v = value.cast<V>();
            }
        },
        f.member);
}

template <class T>
const Field<T>* find_field(const Fields<T>& fields, const std::string& name) {
    for (const Field<T>& f : fields)
        if (name == f.name) return &f;
    return nullptr;
}

// The numpy dtype of the records: a 3-vector is 3 float64, a number float64, a count
// int32, a flag bool.
template <class T>
py::object records_dtype(const Fields<T>& fields) {
    py::list spec;
    for (const Field<T>& f : fields)
        std::visit(
            [&](auto m) {
                using V = std::decay_t<decltype(std::declval<T>().*m)>;
                if constexpr (std::is_same_v<V, Vec3>)
                    spec.append(py::make_tuple(f.name, "<f8", py::make_tuple(3)));
                else if constexpr (std::is_same_v<V, double>)
                    spec.append(py::make_tuple(f.name, "<f8"));
                else if constexpr (std::is_same_v<V, int>)
                    spec.append(py::make_tuple(f.name, "<i4"));
                else
                    spec.append(py::make_tuple(f.name, "?"));
            },
            f.member);
    return py::module_::import("numpy").attr("dtype")(spec);
}

// Properties, the keyword constructor (`extra` sets what is not a field of the table, such
// as a texture's levels; it returns false for a name it does not know), fields, dtype.
template <class T, class Extra>
void def_fields(py::class_<T>& c, const Fields<T>& fields, Extra extra, std::vector<const char*> extra_names = {}) {
    for (const Field<T>& f : fields)
        c.def_property(
            f.name, [f](const T& t) { return get_field(t, f); }, [f](T& t, py::handle v) { set_field(t, f, v); },
            f.doc);
    c.def(py::init([fields, extra](py::kwargs kw) {
              T t;
              for (auto item : kw) {
                  py::handle k = item.first, v = item.second;
                  std::string name = py::str(k);
                  if (const Field<T>* f = find_field(fields, name))
                      set_field(t, *f, v);
                  else if (!extra(t, name, v))
                      throw py::type_error("unknown field '" + name + "'");
              }
              return t;
          }),
          "Every field by keyword; those not given keep the core's default");
    py::list names;
    for (const Field<T>& f : fields) names.append(f.name);
    for (const char* n : extra_names) names.append(n);
    c.attr("fields") = py::tuple(names);
    // Made on first use: numpy is not imported until something needs it (rt starts light).
    auto dtype = [fields](py::handle cls) -> py::object {
        if (!py::hasattr(cls, "_dtype")) py::setattr(cls, "_dtype", records_dtype(fields));
        return cls.attr("_dtype");
    };
    c.def_property_readonly_static("dtype", dtype, "the numpy structured dtype of the records");
    c.def_static(
        "records",
        [fields, dtype](size_t n) {
            py::object a = py::module_::import("numpy").attr("empty")(n, dtype(py::type::of<T>()));
            T t;
            for (const Field<T>& f : fields) a[f.name].attr("__setitem__")(py::ellipsis(), get_field(t, f));
            return a;
        },
        py::arg("n"), "n records of dtype holding the core's defaults, to fill column by column");
    c.def("__repr__", [fields](const T& t) {
        std::string out = py::str(py::type::handle_of<T>().attr("__name__"));
        out += "(";
        for (size_t i = 0; i < fields.size(); ++i)
            out += std::string(i ? ", " : "") + fields[i].name + "=" + std::string(py::repr(get_field(t, fields[i])));
        return out + ")";
    });
}

// Records from a list of T or a structured array whose fields are among `fields` (those
// it lacks keep their defaults), read column by column.
template <class T>
std::vector<T> records_from(py::handle obj, const Fields<T>& fields) {
    if (!py::isinstance<py::array>(obj)) {
        std::vector<T> out;
        for (py::handle r : obj) out.push_back(r.cast<const T&>());
        return out;
    }
    py::array a = py::reinterpret_borrow<py::array>(obj);
    py::object names = a.dtype().attr("names");
    if (names.is_none() || a.ndim() != 1) throw py::value_error("a 1-D structured array (T.dtype) or a list expected");
    std::vector<T> out((size_t)a.shape(0));
    py::object np = py::module_::import("numpy");
    for (py::handle n : names) {
        std::string name = n.cast<std::string>();
        const Field<T>* f = find_field(fields, name);
        if (!f) throw py::value_error("unknown field '" + name + "'");
        std::visit(
            [&](auto m) {
                using V = std::decay_t<decltype(std::declval<T>().*m)>;
                if constexpr (std::is_same_v<V, Vec3>) {
                    auto col = np.attr("ascontiguousarray")(a[n], "float64").cast<Array<double>>();
                    if (col.ndim() != 2 || col.shape(1) != 3) throw py::value_error(name + ": 3 numbers a record");
                    for (size_t i = 0; i < out.size(); ++i) out[i].*m = row3(col, i);
                } else {
                    using C = std::conditional_t<std::is_same_v<V, bool>, bool, V>;
                    auto col = np.attr("ascontiguousarray")(a[n], py::dtype::of<C>()).template cast<Array<C>>();
                    for (size_t i = 0; i < out.size(); ++i) out[i].*m = col.data()[i];
                }
            },
            f->member);
    }
    return out;
}

}  // namespace rt::bind
