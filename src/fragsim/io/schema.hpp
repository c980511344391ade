// Artifact schemas declared once (docs/artifacts.md, section 8). A schema is a function template
//
//   template <class V, class R> void describe(V& v, R& record)
//
// that names every dataset and attribute of an artifact once, with its units, shape and meaning,
// and binds it to the record's member. Three visitors run it: Writer (an ArtifactWriter, R const),
// Reader (an ArtifactReader, with its checks of type, rank, units, rows and finiteness) and
// Catalogue (the list of fields: fragsim-schema prints it as the tables of docs/artifacts.md and
// as the JSON the Python readers use). Adding a field is one line in the schema.
//
// Shapes are written as symbols: "N" (rows), "N+1", "360", "T, G" (row-major rows, columns); a
// symbol binds to the first size seen and every later use must agree (the writer refuses a record
// whose tables disagree, the reader an artifact). Symbols bound inside an `each` item stay local.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "fragsim/io/artifact.hpp"

namespace fragsim::io::schema {

/// One field as the catalogue lists it.
struct Field {
  std::string object;  ///< dataset path ("particles/radius_m"), or the group an attribute is on ("/" the root)
  std::string name;    ///< attribute name; empty for a dataset
  std::string type;    ///< float64, int64, int32, uint8, string
  std::string shape;   ///< datasets: "(N)", "(N, 3)"; attributes: empty
  std::string units;   ///< datasets: the @units text; attributes: empty (the name carries the unit)
  std::string doc;
  [[nodiscard]] bool is_attribute() const { return !name.empty(); }
};

namespace detail {

template <class T> struct Element;
template <> struct Element<double> { static constexpr const char* name = "float64"; static constexpr std::size_t width = 0; };
template <> struct Element<std::int64_t> { static constexpr const char* name = "int64"; static constexpr std::size_t width = 0; };
template <> struct Element<std::int32_t> { static constexpr const char* name = "int32"; static constexpr std::size_t width = 0; };
template <> struct Element<std::uint8_t> { static constexpr const char* name = "uint8"; static constexpr std::size_t width = 0; };
template <> struct Element<Vec3> { static constexpr const char* name = "float64"; static constexpr std::size_t width = 3; };
template <> struct Element<Quat> { static constexpr const char* name = "float64"; static constexpr std::size_t width = 4; };

template <class T>
constexpr const char* attribute_type() {
  if constexpr (std::is_same_v<T, double>) return "float64";
  else if constexpr (std::is_same_v<T, std::string>) return "string";
  else return "int64";  // integers and bools (0/1)
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

/// "T, G" -> {"T", "G"}; "N" -> {"N", ""}.
inline std::pair<std::string_view, std::string_view> split_dims(std::string_view dims) {
  const auto comma = dims.find(',');
  if (comma == std::string_view::npos) return {trim(dims), {}};
  return {trim(dims.substr(0, comma)), trim(dims.substr(comma + 1))};
}

/// A value as an error message quotes it.
template <class T>
std::string text(const T& value) {
  if constexpr (std::is_same_v<T, std::string>) return "'" + value + "'";
  else return std::to_string(value);
}

inline std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}
inline std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = std::min(s.find(',', start), s.size());
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

/// What every visitor shares: the current group, the attribute-name prefix and the shape symbols.
class Scope {
 public:
  /// Path of `name` in the current group.
  [[nodiscard]] std::string path(std::string_view name) const {
    return group_.empty() ? std::string(name) : group_ + "/" + std::string(name);
  }
  /// The current group as an attribute's object ("/" at the root).
  [[nodiscard]] std::string object() const { return group_.empty() ? "/" : group_; }
  [[nodiscard]] std::string attribute_name(std::string_view name) const { return prefix_ + std::string(name); }
  /// Binds a shape symbol to a size known from elsewhere (a row count read before).
  void size(std::string_view symbol, std::size_t n) { symbols_[std::string(symbol)] = n; }

 protected:
  template <class F>
  void in_group(std::string_view name, F&& body) {
    const std::string saved = group_;
    group_ = path(name);
    body();
    group_ = saved;
  }
  template <class F>
  void with_prefix(std::string prefix, F&& body) {
    std::swap(prefix_, prefix);
    body();
    std::swap(prefix_, prefix);
  }
  template <class F>
  void local_symbols(F&& body) {
    const auto saved = symbols_;
    body();
    symbols_ = saved;
  }
  /// The size a dimension token stands for, when known: a number, or a bound symbol plus offset.
  [[nodiscard]] bool resolve(std::string_view token, std::size_t& size) const {
    if (token.empty()) return false;
    if (token.find_first_not_of("0123456789") == std::string_view::npos) {
      size = std::stoul(std::string(token));
      return true;
    }
    const auto [symbol, offset] = parse(token);
    const auto it = symbols_.find(symbol);
    if (it == symbols_.end()) return false;
    size = it->second + offset;
    return true;
  }
  /// Binds the symbol of `token` so that `token` stands for `size`; false when it cannot.
  bool bind(std::string_view token, std::size_t size) {
    if (token.empty()) return true;
    if (token.find_first_not_of("0123456789") == std::string_view::npos) return false;
    const auto [symbol, offset] = parse(token);
    if (size < offset) return false;
    symbols_[symbol] = size - offset;
    return true;
  }

 private:
  static std::pair<std::string, std::size_t> parse(std::string_view token) {
    const auto plus = token.find('+');
    if (plus == std::string_view::npos) return {std::string(token), 0};
    return {std::string(trim(token.substr(0, plus))), std::stoul(std::string(trim(token.substr(plus + 1))))};
  }
  std::string group_, prefix_;
  std::map<std::string, std::size_t> symbols_;
};

/// What the writer and the reader walk alike: the groups, by their names in the file.
class FileWalk : public Scope {
 public:
  template <class F>
  void group(std::string_view name, std::string_view /*doc_name*/, F&& body) {
    in_group(name, body);
  }
  template <class F>
  void group(std::string_view name, F&& body) {
    in_group(name, body);
  }
  /// One group per item, named `key(k, item)` in the current group (reading: the items already
  /// sized, by a column or a size attribute).
  template <class Items, class Key, class F>
  void each(std::string_view /*doc_name*/, Items& items, Key key, F&& body) {
    for (std::size_t k = 0; k < items.size(); ++k)
      local_symbols([&] { in_group(key(k, items[k]), [&] { body(items[k]); }); });
  }
};

}  // namespace detail

/// Writes a record (R const) through an ArtifactWriter; refuses tables whose shapes disagree.
class Writer : public detail::FileWalk {
 public:
  static constexpr bool reads = false;
  explicit Writer(ArtifactWriter& w) : w_(w) {}

  template <class T>
  void data(std::string_view name, std::string_view units, const std::vector<T>& values, std::string_view dims,
            std::string_view /*doc*/) {
    const auto [rows_token, columns_token] = detail::split_dims(dims);
    std::size_t columns = 1, rows = values.size();
    if (detail::Element<T>::width == 0 && !columns_token.empty()) {
      if (!resolve(columns_token, columns) || columns == 0 || values.size() % columns != 0)
        refuse(name, std::to_string(values.size()) + " values do not fill rows of '" + std::string(columns_token) + "'");
      rows = values.size() / columns;
    }
    check_rows(name, rows_token, rows);
    const std::string p = path(name);
    if constexpr (detail::Element<T>::width > 0) {
      w_.write(p, std::span<const T>(values), units);
    } else if (!columns_token.empty()) {
      w_.write_rows(p, std::span<const T>(values), columns, units);
    } else {
      w_.write(p, std::span<const T>(values), units);
    }
  }
  template <class T>
  void attr(std::string_view name, const T& value, std::string_view /*doc*/) {
    if constexpr (std::is_same_v<T, bool>) w_.set_attribute(object(), attribute_name(name), std::int64_t{value});
    else w_.set_attribute(object(), attribute_name(name), value);
  }
  /// An attribute computed from the record (a count, a flag) or fixed by the schema (a legend);
  /// the reader checks it.
  template <class T>
  void derived(std::string_view name, const T& value, std::string_view doc) { attr(name, value, doc); }
  template <class E>
  void attr_enum(std::string_view name, const E& value, std::initializer_list<E> /*all*/, std::string_view /*doc*/) {
    w_.set_attribute(object(), attribute_name(name), std::string_view(to_string(value)));
  }
  /// A dataset of storage type S, one row per item, the value `project(item)`.
  template <class S, class Items, class Project>
  void column(std::string_view name, std::string_view units, const Items& items, Project project, std::string_view dims,
              std::string_view doc) {
    std::vector<S> values;
    values.reserve(items.size());
    for (const auto& item : items) values.push_back(static_cast<S>(project(item)));
    data(name, units, values, dims, doc);
  }
  /// One dataset every item holds alike (`project(item)`, a vector), written from the first.
  template <class S, class Items, class Project>
  void shared(std::string_view name, std::string_view units, const Items& items, Project project, std::string_view dims,
              std::string_view doc) {
    data(name, units, items.empty() ? std::vector<S>{} : std::vector<S>(project(items.front())), dims, doc);
  }
  /// The number of `items` as an integer attribute, binding `dim`.
  template <class Items>
  void size_attr(std::string_view name, const Items& items, std::string_view dim, std::string_view doc) {
    check_rows(name, dim, items.size());
    attr(name, static_cast<std::int64_t>(items.size()), doc);
  }
  /// A string attribute with one entry per item (`project(item)`), comma-separated, binding `dim`.
  template <class Items, class Project>
  void text_column(std::string_view name, const Items& items, Project project, std::string_view dim,
                   std::string_view doc) {
    check_rows(name, dim, items.size());
    std::vector<std::string> entries;
    for (const auto& item : items) {
      entries.push_back(project(item));
      if (entries.back().find(',') != std::string::npos)
        refuse(name, "entry '" + entries.back() + "' holds a comma (the list's separator)");
    }
    attr(name, detail::join(entries), doc);
  }
  /// Fields every item holds alike, stored once, from the first item (none without items).
  template <class Items, class F>
  void of_first(const Items& items, F&& body) {
    if (!items.empty()) body(items.front());
  }
  /// Items stored as attributes named after them: `list` holds their names (comma-separated) and
  /// each item's attributes are prefixed with its name.
  template <class Items, class Name, class F>
  void named(std::string_view list, std::string_view /*doc_name*/, const Items& items, Name name_of, F&& body) {
    std::vector<std::string> names;
    for (const auto& item : items) names.push_back(name_of(item));
    attr(list, detail::join(names), "");
    for (const auto& item : items) with_prefix(name_of(item), [&] { body(item); });
  }

 private:
  void check_rows(std::string_view name, std::string_view token, std::size_t rows) {
    std::size_t expected = 0;
    if (resolve(token, expected)) {
      if (expected != rows)
        refuse(name, std::to_string(rows) + " rows, expected " + std::to_string(expected) + " ('" + std::string(token) + "')");
    } else if (!bind(token, rows)) {
      refuse(name, std::to_string(rows) + " rows do not fit '" + std::string(token) + "'");
    }
  }
  [[noreturn]] void refuse(std::string_view name, const std::string& why) const {
    throw std::invalid_argument(w_.target().string() + ": /" + path(name) + ": " + why);
  }
  ArtifactWriter& w_;
};

/// Reads a record through an ArtifactReader, with its checks; rows are checked against the symbols.
class Reader : public detail::FileWalk {
 public:
  static constexpr bool reads = true;
  explicit Reader(const ArtifactReader& r) : r_(r) {}

  template <class T>
  void data(std::string_view name, std::string_view units, std::vector<T>& values, std::string_view dims,
            std::string_view /*doc*/) {
    const auto [rows_token, columns_token] = detail::split_dims(dims);
    std::size_t expected = 0;
    const bool known = resolve(rows_token, expected);
    const std::optional<std::size_t> rows = known ? std::optional<std::size_t>(expected) : any_rows;
    const std::string p = path(name);
    std::size_t columns = 1;
    if constexpr (std::is_same_v<T, Vec3>) {
      values = r_.read_vec3(p, units, rows);
    } else if constexpr (std::is_same_v<T, Quat>) {
      values = r_.read_quat(p, units, rows);
    } else if (!columns_token.empty()) {
      if (!resolve(columns_token, columns)) {
        const std::vector<std::size_t> shape = r_.shape(p);
        columns = shape.size() == 2 ? shape[1] : 0;
        bind(columns_token, columns);
      }
      values = r_.read_rows<T>(p, columns, units, rows);
    } else {
      values = r_.read<T>(p, units, rows);
    }
    if (!known && !bind(rows_token, columns == 0 ? 0 : values.size() / columns))
      throw ArtifactError(r_.path().string() + ": /" + p + ": " + std::to_string(values.size()) +
                          " rows, fewer than '" + std::string(rows_token) + "' needs");
  }
  template <class T>
  void attr(std::string_view name, T& value, std::string_view /*doc*/) {
    const std::string o = object(), n = attribute_name(name);
    if constexpr (std::is_same_v<T, double>) value = r_.double_attribute(o, n);
    else if constexpr (std::is_same_v<T, std::string>) value = r_.string_attribute(o, n);
    else if constexpr (std::is_same_v<T, bool>) value = r_.int_attribute(o, n) != 0;
    else value = static_cast<T>(r_.int_attribute(o, n));
  }
  template <class T>
  void derived(std::string_view name, const T& value, std::string_view doc) {
    using Stored = std::conditional_t<std::is_same_v<T, bool>, std::int64_t, T>;  // a flag: exactly 0 or 1
    Stored stored{};
    attr(name, stored, doc);
    if (stored != static_cast<Stored>(value))
      throw ArtifactError(r_.path().string() + ": attribute '" + attribute_name(name) + "' of '" + object() + "' is " +
                          detail::text(stored) + ", expected " + detail::text(static_cast<Stored>(value)) +
                          " (from the data)");
  }
  template <class E>
  void attr_enum(std::string_view name, E& value, std::initializer_list<E> all, std::string_view /*doc*/) {
    const std::string text = r_.string_attribute(object(), attribute_name(name));
    std::string known;
    for (const E e : all) {
      if (to_string(e) == text) {
        value = e;
        return;
      }
      known += (known.empty() ? "" : ", ") + std::string(to_string(e));
    }
    throw ArtifactError(r_.path().string() + ": attribute '" + attribute_name(name) + "' of '" + object() + "' is '" +
                        text + "', expected one of " + known);
  }
  template <class S, class Items, class Project>
  void column(std::string_view name, std::string_view units, Items& items, Project project, std::string_view dims,
              std::string_view doc) {
    std::vector<S> values;
    data(name, units, values, dims, doc);
    items.resize(values.size());
    for (std::size_t k = 0; k < values.size(); ++k) {
      auto& member = project(items[k]);
      member = static_cast<std::remove_reference_t<decltype(member)>>(values[k]);
    }
  }
  template <class S, class Items, class Project>
  void shared(std::string_view name, std::string_view units, Items& items, Project project, std::string_view dims,
              std::string_view doc) {
    std::vector<S> values;
    data(name, units, values, dims, doc);
    for (auto& item : items) project(item) = values;
  }
  template <class Items>
  void size_attr(std::string_view name, Items& items, std::string_view dim, std::string_view doc) {
    std::int64_t n = 0;
    attr(name, n, doc);
    std::size_t expected = 0;
    if (n < 0 || (resolve(dim, expected) && expected != static_cast<std::size_t>(n)))
      throw ArtifactError(r_.path().string() + ": attribute '" + attribute_name(name) + "' of '" + object() + "' is " +
                          std::to_string(n) + (n < 0 ? ", expected a count >= 0" : ", expected " + std::to_string(expected)));
    bind(dim, static_cast<std::size_t>(n));
    items.resize(static_cast<std::size_t>(n));
  }
  template <class Items, class Project>
  void text_column(std::string_view name, Items& items, Project project, std::string_view dim, std::string_view doc) {
    std::string text;
    attr(name, text, doc);
    const std::vector<std::string> entries = detail::split(text);
    std::size_t expected = 0;
    const bool known = resolve(dim, expected);
    if (known ? expected != entries.size() : !bind(dim, entries.size()))
      throw ArtifactError(r_.path().string() + ": attribute '" + attribute_name(name) + "' of '" + object() + "' has " +
                          std::to_string(entries.size()) + " entries, " +
                          (known ? "expected " + std::to_string(expected)
                                 : "too few for its dimension '" + std::string(dim) + "'"));
    items.resize(entries.size());
    for (std::size_t k = 0; k < entries.size(); ++k) project(items[k]) = entries[k];
  }
  /// Reads the shared fields into every item (the items sized before), as the writer took them
  /// from the first: a reader of items[k] sees what was written, whatever k.
  template <class Items, class F>
  void of_first(Items& items, F&& body) {
    for (auto& item : items) body(item);
  }
  template <class Items, class Name, class F>
  void named(std::string_view list, std::string_view /*doc_name*/, Items& items, Name name_of, F&& body) {
    std::string text;
    attr(list, text, "");
    const std::vector<std::string> names = detail::split(text);
    items.resize(names.size());
    for (std::size_t k = 0; k < names.size(); ++k) {
      name_of(items[k]) = names[k];
      with_prefix(names[k], [&] { body(items[k]); });
    }
  }

 private:
  const ArtifactReader& r_;
};

/// Lists the fields of a schema, each once (a group described twice, or a prototype item of a
/// list, adds none twice). Run it on a default-constructed record.
class Catalogue : public detail::Scope {
 public:
  static constexpr bool reads = false;

  template <class T>
  void data(std::string_view name, std::string_view units, const std::vector<T>& /*values*/, std::string_view dims,
            std::string_view doc) {
    const auto [rows, columns] = detail::split_dims(dims);
    std::string shape = "(" + std::string(rows);
    if (detail::Element<T>::width > 0) shape += ", " + std::to_string(detail::Element<T>::width);
    else if (!columns.empty()) shape += ", " + std::string(columns);
    add({path(name), "", detail::Element<T>::name, shape + ")", std::string(units), std::string(doc)});
  }
  template <class T>
  void attr(std::string_view name, const T& /*value*/, std::string_view doc) {
    add({object(), attribute_name(name), detail::attribute_type<T>(), "", "", std::string(doc)});
  }
  template <class T>
  void derived(std::string_view name, const T& value, std::string_view doc) { attr(name, value, doc); }
  template <class E>
  void attr_enum(std::string_view name, const E& /*value*/, std::initializer_list<E> all, std::string_view doc) {
    std::string values;
    for (const E e : all) {
      if (!values.empty()) values += ", ";
      values += '`';
      values += to_string(e);
      values += '`';
    }
    add({object(), attribute_name(name), "string", "", "", std::string(doc) + (doc.empty() ? "" : ": ") + values});
  }
  template <class S, class Items, class Project>
  void column(std::string_view name, std::string_view units, const Items& /*items*/, Project /*project*/,
              std::string_view dims, std::string_view doc) {
    data(name, units, std::vector<S>{}, dims, doc);
  }
  template <class S, class Items, class Project>
  void shared(std::string_view name, std::string_view units, const Items& /*items*/, Project /*project*/,
              std::string_view dims, std::string_view doc) {
    data(name, units, std::vector<S>{}, dims, doc);
  }
  template <class Items>
  void size_attr(std::string_view name, const Items& /*items*/, std::string_view /*dim*/, std::string_view doc) {
    attr(name, std::int64_t{0}, doc);
  }
  template <class F>
  void group(std::string_view /*name*/, std::string_view doc_name, F&& body) {
    in_group(doc_name, body);
  }
  template <class F>
  void group(std::string_view name, F&& body) {
    in_group(name, body);
  }
  template <class Items, class Key, class F>
  void each(std::string_view doc_name, const Items& /*items*/, Key /*key*/, F&& body) {
    typename Items::value_type prototype{};
    in_group(doc_name, [&] { body(prototype); });
  }
  template <class Items, class Project>
  void text_column(std::string_view name, const Items& /*items*/, Project /*project*/, std::string_view /*dim*/,
                   std::string_view doc) {
    attr(name, std::string(), doc);
  }
  template <class Items, class F>
  void of_first(const Items& /*items*/, F&& body) {
    typename Items::value_type prototype{};
    body(prototype);
  }
  template <class Items, class Name, class F>
  void named(std::string_view list, std::string_view doc_name, const Items& /*items*/, Name /*name_of*/, F&& body) {
    attr(list, std::string(), "names of the items below, comma-separated");
    typename Items::value_type prototype{};
    with_prefix(std::string(doc_name), [&] { body(prototype); });
  }

  [[nodiscard]] const std::vector<Field>& fields() const { return fields_; }

 private:
  void add(Field f) {
    if (seen_.insert(f.object + "@" + f.name).second) fields_.push_back(std::move(f));
  }
  std::vector<Field> fields_;
  std::set<std::string> seen_;
};

// ---- tables of columns: one dataset per row, one row of the dataset per item ------------------

/// The member types a column of items may bind, each stored as its own type.
template <class R>
using ColumnMember = std::variant<double R::*, std::int64_t R::*, std::int32_t R::*, Vec3 R::*>;
/// A dataset with one row per item, bound to a member of the items' type R.
template <class R>
struct Column {
  const char* name;
  const char* units;
  ColumnMember<R> member;
  const char* doc;
};

/// The columns of `table`, in its order, one row per item of `items`, all of shape `dim`.
template <class V, class Items, class R, std::size_t N>
void columns(V& v, Items& items, const Column<R> (&table)[N], std::string_view dim) {
  for (const auto& c : table)
    std::visit(
        [&](auto member) {
          using Stored = std::remove_reference_t<decltype(std::declval<R&>().*member)>;
          v.template column<Stored>(c.name, c.units, items, [&](auto& x) -> auto& { return x.*member; }, dim, c.doc);
        },
        c.member);
}

/// An artifact of schema `name`, version `version`, written from `record` by `describe` (a generic
/// lambda that runs the schema function: `[](auto& v, auto& r) { describe_fit(v, r); }`).
template <class R, class Describe>
void write_artifact(const std::filesystem::path& target, Provenance provenance, const char* name,
                    std::int64_t version, const R& record, Describe describe) {
  provenance.schema_name = name;
  provenance.schema_version = version;
  ArtifactWriter w(target, provenance);
  Writer v(w);
  describe(v, record);
  w.commit();
}

/// The record `describe` reads, with the Reader's checks.
template <class R, class Describe>
R read_record(const ArtifactReader& reader, Describe describe) {
  R record{};
  Reader v(reader);
  describe(v, record);
  return record;
}

/// The fields `describe` declares, listed from a default-constructed record.
template <class R, class Describe>
std::vector<Field> fields_of(Describe describe) {
  R record{};
  Catalogue v;
  describe(v, record);
  return v.fields();
}

}  // namespace fragsim::io::schema
