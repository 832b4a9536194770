#pragma once
// Checks an XDMF sidecar against the HDF5 file it points into, the way
// ParaView's reader would use it: the XML is parsed strictly (the subset the
// project writes: a prolog, elements, double-quoted attributes, text; no
// comments, entities or CDATA), and every DataItem is resolved: Format
// "HDF", its text `file.h5:/path` names a dataset of that file (relative to
// the sidecar's folder), whose shape is the DataItem's Dimensions and whose
// number type is its NumberType and Precision (XDMF's defaults Float and 4
// where they are not given: Float 8 is float64, Int 4 int32, UInt 4 uint32,
// Char 1 int8, UChar 1 uint8). Within a uniform grid, the geometry is N x 3
// and every node-centred attribute has the topology's N rows and the columns
// of its AttributeType (Scalar 1, Vector 3, Tensor 9).
#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/hdf5_file.hpp"
#include "run_binary.hpp"

namespace mixstress::testing {

struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::string text;  // the character data directly inside it
  std::vector<XmlElement> children;
  std::string attr(const std::string& key, const std::string& otherwise = "") const {
    const auto it = attrs.find(key);
    return it == attrs.end() ? otherwise : it->second;
  }
};

// Throws std::runtime_error naming the line of the first fault.
class XmlParser {
 public:
  explicit XmlParser(const std::string& s) : s_(s) {}
  XmlElement document() {
    skip_space();
    if (s_.compare(at_, 5, "<?xml") == 0) {
      const std::size_t end = s_.find("?>", at_);
      if (end == std::string::npos) fail("the prolog <?xml is not closed");
      at_ = end + 2;
    }
    skip_space();
    XmlElement root = element();
    skip_space();
    if (at_ != s_.size()) fail("text after the root element");
    return root;
  }

 private:
  const std::string& s_;
  std::size_t at_ = 0;

  [[noreturn]] void fail(const std::string& why) const {
    const auto line = 1 + std::count(s_.begin(), s_.begin() + std::ptrdiff_t(std::min(at_, s_.size())), '\n');
    throw std::runtime_error(fmt::format("line {}: {}", line, why));
  }
  bool skip_space() {
    const std::size_t from = at_;
    while (at_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[at_]))) ++at_;
    return at_ > from;
  }
  bool peek(const char* t) const { return s_.compare(at_, std::strlen(t), t) == 0; }
  void expect(char c) {
    if (at_ >= s_.size() || s_[at_] != c) fail(fmt::format("'{}' expected", c));
    ++at_;
  }
  std::string name() {
    const std::size_t from = at_;
    const auto ok = [&](char c, bool first) {
      return std::isalpha(static_cast<unsigned char>(c)) || c == '_' ||
             (!first && (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.'));
    };
    while (at_ < s_.size() && ok(s_[at_], at_ == from)) ++at_;
    if (at_ == from) fail("a name expected");
    return s_.substr(from, at_ - from);
  }
  XmlElement element() {
    expect('<');
    XmlElement e;
    e.name = name();
    for (;;) {
      const bool space = skip_space();
      if (peek("/>")) {
        at_ += 2;
        return e;
      }
      if (peek(">")) break;
      if (!space) fail("a space expected before an attribute of <" + e.name + ">");
      const std::string key = name();
      expect('=');
      expect('"');
      const std::size_t end = s_.find('"', at_);
      if (end == std::string::npos) fail("attribute " + key + " of <" + e.name + "> is not closed");
      const std::string value = s_.substr(at_, end - at_);
      if (value.find_first_of("<&") != std::string::npos) fail("'<' or '&' in attribute " + key);
      if (!e.attrs.emplace(key, value).second) fail("attribute " + key + " twice in <" + e.name + ">");
      at_ = end + 1;
    }
    ++at_;
    content(e);
    return e;
  }
  void content(XmlElement& e) {
    for (;;) {
      if (at_ >= s_.size()) fail("<" + e.name + "> is not closed");
      if (peek("</")) {
        at_ += 2;
        const std::string closing = name();
        if (closing != e.name) fail("</" + closing + "> closes <" + e.name + ">");
        skip_space();
        expect('>');
        return;
      }
      if (peek("<!") || peek("<?")) fail("a comment, CDATA or processing instruction (not expected in a sidecar)");
      if (s_[at_] == '<') {
        e.children.push_back(element());
      } else {
        if (s_[at_] == '&' || s_[at_] == '>') fail(fmt::format("'{}' in the text of <{}>", s_[at_], e.name));
        e.text += s_[at_++];
      }
    }
  }
};

struct XdmfReport {
  int data_items = 0;  // resolved without a problem
  std::vector<std::string> problems;
  bool ok() const { return problems.empty(); }
  std::string text() const {
    std::string t;
    for (const auto& p : problems) t += p + "\n";
    return t;
  }
};

namespace xdmf_detail {

inline std::string trimmed(const std::string& s) {
  const auto from = s.find_first_not_of(" \t\r\n"), to = s.find_last_not_of(" \t\r\n");
  return from == std::string::npos ? std::string() : s.substr(from, to - from + 1);
}

// Whitespace-separated non-negative integers ("5 3"); nullopt if not that.
inline std::optional<std::vector<hsize_t>> dimensions(const std::string& s) {
  std::vector<hsize_t> d;
  const char* p = s.c_str();
  for (;;) {
    while (*p == ' ') ++p;
    if (*p == '\0') break;
    if (!std::isdigit(static_cast<unsigned char>(*p))) return std::nullopt;
    char* end = nullptr;
    d.push_back(std::strtoull(p, &end, 10));
    p = end;
  }
  if (d.empty()) return std::nullopt;
  return d;
}

inline std::string dims_text(const std::vector<hsize_t>& d) {
  std::string t = "[";  // (appended: GCC 12 warns falsely on "literal" + std::string&&, -Wrestrict)
  for (std::size_t i = 0; i < d.size(); ++i) t.append(i ? " " : "").append(std::to_string(d[i]));
  return t.append("]");
}

// "float64", "int32", "uint8" ... of an HDF5 type, or of an XDMF pair.
inline std::string type_name(bool is_float, bool is_signed, std::size_t bytes) {
  return fmt::format("{}{}", is_float ? "float" : is_signed ? "int" : "uint", 8 * bytes);
}
inline std::optional<std::string> xdmf_type(const std::string& number_type, const std::string& precision) {
  const bool is_float = number_type == "Float", is_char = number_type == "Char" || number_type == "UChar";
  if (!is_float && !is_char && number_type != "Int" && number_type != "UInt") return std::nullopt;
  if (precision != "1" && precision != "2" && precision != "4" && precision != "8") return std::nullopt;
  const std::size_t bytes = is_char ? 1 : std::size_t(std::stoi(precision));
  if (is_float && bytes < 4) return std::nullopt;
  return type_name(is_float, number_type == "Int" || number_type == "Char" || is_float, bytes);
}
inline std::string hdf5_type(hid_t ds) {
  const h5::Handle t(H5Dget_type(ds), H5Tclose);
  const H5T_class_t cls = t.get() < 0 ? H5T_NO_CLASS : H5Tget_class(t.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) return fmt::format("HDF5 type class {}", int(cls));
  return type_name(cls == H5T_FLOAT, cls == H5T_FLOAT || H5Tget_sign(t.get()) == H5T_SGN_2, H5Tget_size(t.get()));
}

class Checker {
 public:
  explicit Checker(std::filesystem::path dir) : dir_(std::move(dir)) {}
  XdmfReport report;

  void walk(const XmlElement& e) {
    if (e.name == "Grid") return grid(e);
    if (e.name == "DataItem") return (void)data_item(e);
    for (const XmlElement& c : e.children) walk(c);
  }

 private:
  std::filesystem::path dir_;
  std::map<std::string, h5::File> files_;

  void problem(const std::string& p) { report.problems.push_back(p); }

  h5::File* file(const std::string& name) {
    if (auto it = files_.find(name); it != files_.end()) return &it->second;
    try {
      return &files_.emplace(name, h5::File::open((dir_ / name).string())).first->second;
    } catch (const std::exception& e) {
      problem(fmt::format("{}: cannot open the HDF5 file: {}", name, e.what()));
      return nullptr;
    }
  }

  // The DataItem's declared Dimensions if it resolves, else nullopt (and a problem).
  std::optional<std::vector<hsize_t>> data_item(const XmlElement& e) {
    const std::string ref = trimmed(e.text), where = "DataItem " + ref;
    const auto declared = dimensions(e.attr("Dimensions"));
    const auto want = xdmf_type(e.attr("NumberType", "Float"), e.attr("Precision", "4"));
    const std::size_t colon = ref.find(":/"), before = report.problems.size();
    if (!e.children.empty()) problem(where + ": has child elements");
    if (e.attr("Format") != "HDF") problem(where + ": Format is \"" + e.attr("Format") + "\", not \"HDF\"");
    if (!declared) problem(where + ": Dimensions \"" + e.attr("Dimensions") + "\" is not a list of sizes");
    if (!want)
      problem(where + ": NumberType/Precision \"" + e.attr("NumberType") + "\"/\"" + e.attr("Precision") + "\" is not a number type");
    if (colon == std::string::npos || colon == 0) problem(where + ": not of the form file.h5:/path");
    if (report.problems.size() != before) return std::nullopt;
    h5::File* f = file(ref.substr(0, colon));
    if (!f) return std::nullopt;
    const std::string path = ref.substr(colon + 1);
    bool exists = false;
    try {
      exists = f->has(path);
    } catch (const std::exception&) {
    }
    const h5::Handle ds(exists ? H5Dopen2(f->id(), path.c_str(), H5P_DEFAULT) : -1, H5Dclose);
    if (!exists || ds.get() < 0) {
      problem(where + (exists ? ": not a dataset" : ": no such dataset in the file"));
      return std::nullopt;
    }
    const h5::Handle space(H5Dget_space(ds.get()), H5Sclose);
    const int rank = space.get() < 0 ? -1 : H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> shape(std::size_t(std::max(rank, 0)));
    if (rank < 0 || H5Sget_simple_extent_dims(space.get(), shape.data(), nullptr) < 0) shape = {};
    if (shape != *declared)
      problem(fmt::format("{}: the dataset's shape is {}, the DataItem's Dimensions {}", where, dims_text(shape), dims_text(*declared)));
    if (const std::string have = hdf5_type(ds.get()); have != *want)
      problem(fmt::format("{}: the dataset is {}, the DataItem says {} (NumberType \"{}\" Precision \"{}\")", where, have, *want,
                          e.attr("NumberType", "Float"), e.attr("Precision", "4")));
    if (report.problems.size() != before) return std::nullopt;
    ++report.data_items;
    return declared;
  }

  // The one DataItem child of a Geometry or Attribute, resolved.
  std::optional<std::vector<hsize_t>> only_item(const XmlElement& e, const std::string& where) {
    if (e.children.size() != 1 || e.children[0].name != "DataItem") {
      problem(where + ": holds " + std::to_string(e.children.size()) + " elements, not one DataItem");
      for (const XmlElement& c : e.children) walk(c);
      return std::nullopt;
    }
    return data_item(e.children[0]);
  }

  void grid(const XmlElement& g) {
    const std::string where = "Grid " + g.attr("Name");
    if (g.attr("GridType", "Uniform") == "Collection") {
      for (const XmlElement& c : g.children) {
        if (c.name != "Grid") problem(where + ": a collection holding <" + c.name + ">");
        else if (g.attr("CollectionType") == "Temporal" &&
                 std::none_of(c.children.begin(), c.children.end(), [](const XmlElement& t) { return t.name == "Time"; }))
          problem(where + ": the temporal collection's grid " + c.attr("Name") + " has no Time");
        walk(c);
      }
      return;
    }
    std::optional<hsize_t> nodes;
    int topologies = 0, geometries = 0;
    std::map<std::string, int> names;
    for (const XmlElement& c : g.children) {
      if (c.name == "Topology") {
        ++topologies;
        const auto n = dimensions(c.attr("NumberOfElements"));
        if (c.attr("TopologyType") != "Polyvertex" || !n || n->size() != 1)
          problem(where + ": a Topology other than Polyvertex of NumberOfElements N");
        else nodes = (*n)[0];
      }
    }
    for (const XmlElement& c : g.children) {
      if (c.name == "Topology" || c.name == "Information") continue;
      if (c.name == "Time") {
        char* end = nullptr;
        const std::string v = c.attr("Value");
        std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0') problem(where + ": Time Value \"" + v + "\" is not a number");
      } else if (c.name == "Geometry") {
        ++geometries;
        const auto d = only_item(c, where + " Geometry");
        if (c.attr("GeometryType") != "XYZ") problem(where + ": GeometryType \"" + c.attr("GeometryType") + "\", not XYZ");
        if (d && nodes && *d != std::vector<hsize_t>{*nodes, 3})
          problem(where + ": the Geometry's Dimensions are " + dims_text(*d) +
                  ", not [N 3] of the Topology's N = " + std::to_string(*nodes));
      } else if (c.name == "Attribute") {
        attribute(c, where, nodes, ++names[c.attr("Name")]);
      } else {
        problem(where + ": an unexpected <" + c.name + ">");
        walk(c);
      }
    }
    if (topologies != 1 || geometries != 1)
      problem(fmt::format("{}: {} Topology and {} Geometry elements, not one of each", where, topologies, geometries));
  }

  void attribute(const XmlElement& a, const std::string& grid, std::optional<hsize_t> nodes, int seen) {
    const std::string where = grid + " Attribute " + a.attr("Name"), type = a.attr("AttributeType", "Scalar");
    if (a.attr("Name").empty()) problem(where + ": no Name");
    if (seen > 1) problem(where + ": the name twice in the grid");
    if (a.attr("Center", "Node") != "Node") problem(where + ": Center \"" + a.attr("Center") + "\", not Node");
    const auto d = only_item(a, where);
    if (!d || !nodes) return;
    const hsize_t columns = type == "Scalar" ? 1 : type == "Vector" ? 3 : type == "Tensor" ? 9 : 0;
    if (columns == 0) return problem(where + ": AttributeType \"" + type + "\" is not Scalar, Vector or Tensor");
    const bool fits = (*d)[0] == *nodes && (d->size() == 2 ? (*d)[1] == columns : d->size() == 1 && columns == 1);
    if (!fits)
      problem(
          fmt::format("{}: Dimensions {} are not [N {}] of a {} of the Topology's N = {}", where, dims_text(*d), columns, type, *nodes));
  }
};

}  // namespace xdmf_detail

// The sidecar's text against the HDF5 files in dir.
inline XdmfReport check_xdmf(const std::string& xml, const std::filesystem::path& dir) {
  XmlElement root;
  try {
    root = XmlParser(xml).document();
  } catch (const std::runtime_error& e) {
    return {0, {std::string("not well-formed: ") + e.what()}};
  }
  xdmf_detail::Checker c(dir);
  if (root.name != "Xdmf") c.report.problems.push_back("the root element is <" + root.name + ">, not <Xdmf>");
  c.walk(root);
  if (c.report.ok() && c.report.data_items == 0) c.report.problems.push_back("no DataItem");
  return c.report;
}

inline XdmfReport check_xdmf_file(const std::filesystem::path& xmf) {
  if (!std::filesystem::exists(xmf)) return {0, {xmf.string() + ": no such file"}};
  return check_xdmf(slurp(xmf), xmf.parent_path());
}

}  // namespace mixstress::testing
