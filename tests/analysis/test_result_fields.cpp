// The result fields (analysis/result_fields.hpp) against what the outputs hold: every declared
// field is in STATS.h5 (an attribute, a dataset or a group by its kind) and in the JSON summary
// (bulk arrays left out), nothing else is in either, and the scalars agree between the two.
// tests/python/test_results.py checks the Python dicts against both.
#include <doctest/doctest.h>

#include <unistd.h>

#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "analysis/analyze.hpp"
#include "analysis/result_fields.hpp"
#include "engine/h5.hpp"
#include "synthetic_run.hpp"

using namespace av::analysis;
using av::analysis::testing::SyntheticRun;
using av::analysis::testing::write_synthetic_run;
namespace fs = std::filesystem;
namespace h5 = av::h5;
using nlohmann::json;

namespace {

enum class Kind { scalar, pair, strings, array, bulk_array, object, bulk_object, absent };

/// One declared field: where it is in STATS.h5 (group path, name) and in the JSON (pointer).
struct Field {
  std::string group, name; ///< HDF5: the group holding it and its name there
  json::json_pointer pointer;
  Kind kind;
  json value; ///< a scalar's value as the declaration gave it (NaN as NaN, not null)
};

/// The declarations as a list of fields, walked like the writers walk them.
class Collector {
public:
  std::vector<Field> fields;

  void value(const std::string& n, double x) { add(n, Kind::scalar, x); }
  void value(const std::string& n, std::int64_t x) { add(n, Kind::scalar, x); }
  void value(const std::string& n, bool x) { add(n, Kind::scalar, x); }
  void value(const std::string& n, const std::string& x) { add(n, Kind::scalar, x); }
  void value(const std::string& n, fields::Pair) { add(n, Kind::pair, nullptr); }
  void value(const std::string& n, const std::vector<std::string>&) {
    add(n, Kind::strings, nullptr);
  }
  template <class T>
  void array(const std::string& n, const std::vector<T>&, const std::string&, fields::Bulk b) {
    add(n, b == fields::Bulk::yes ? Kind::bulk_array : Kind::array, nullptr);
  }
  template <class F> void object(const std::string& n, F&& body, const std::string& = "") {
    add(n, Kind::object, nullptr);
    const std::size_t at = fields.size();
    enter(n, n);
    body(*this);
    leave();
    // An object of bulk arrays only is left out of the JSON like them.
    bool bulk_only = fields.size() > at;
    for (std::size_t k = at; k < fields.size(); ++k)
      bulk_only = bulk_only && fields[k].kind == Kind::bulk_array;
    if (bulk_only)
      fields[at - 1].kind = Kind::bulk_object;
  }
  template <class F> void optional(const std::string& n, bool present, F&& body) {
    if (present)
      object(n, body);
    else
      add(n, Kind::absent, nullptr);
  }
  template <class N, class F>
  void list(const std::string& n, std::size_t count, N&& name_of, F&& body) {
    add(n, Kind::object, nullptr);
    enter(n, n);
    for (std::size_t i = 0; i < count; ++i) {
      fields.push_back({group_.back(), name_of(i), pointer_.back() / i, Kind::object, nullptr});
      enter(name_of(i), std::to_string(i));
      body(*this, i);
      leave();
    }
    leave();
  }

private:
  std::vector<std::string> group_{""};
  std::vector<json::json_pointer> pointer_{json::json_pointer()};

  void add(const std::string& n, Kind k, json v) {
    fields.push_back({group_.back(), n, pointer_.back() / n, k, std::move(v)});
  }
  void enter(const std::string& h5_name, const std::string& json_name) {
    group_.push_back(group_.back() + "/" + h5_name);
    pointer_.push_back(pointer_.back() / json_name);
  }
  void leave() {
    group_.pop_back();
    pointer_.pop_back();
  }
};

herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::set<std::string>*>(out)->insert(name);
  return 0;
}

std::set<std::string> attribute_names(hid_t obj) {
  std::set<std::string> out;
  hsize_t at = 0;
  REQUIRE(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &at, collect_attr, &out) >= 0);
  return out;
}

bool is_group(hid_t parent, const std::string& name) {
  H5O_info_t info;
  REQUIRE(H5Oget_info_by_name2(parent, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) >= 0);
  return info.type == H5O_TYPE_GROUP;
}

/// Every attribute ("group@name", `units` left out), dataset and group ("group/name") in a file.
void walk(hid_t g, const std::string& path, std::set<std::string>& out) {
  for (const std::string& a : attribute_names(g))
    if (a != "units")
      out.insert(path + "@" + a);
  for (const std::string& c : h5::children(g)) {
    out.insert(path + "/" + c);
    if (is_group(g, c)) {
      const h5::Handle sub = h5::open_group(g, c);
      walk(sub.get(), path + "/" + c, out);
    }
  }
}

/// Every key of a JSON document, as pointers.
void walk(const json& j, const json::json_pointer& at, std::set<std::string>& out) {
  if (j.is_object())
    for (const auto& [k, v] : j.items()) {
      out.insert((at / k).to_string());
      walk(v, at / k, out);
    }
  else if (j.is_array() && !j.empty() && j.front().is_object())
    for (std::size_t i = 0; i < j.size(); ++i) {
      out.insert((at / std::to_string(i)).to_string());
      walk(j[i], at / std::to_string(i), out);
    }
}

fs::path scratch() {
  const fs::path d =
      fs::temp_directory_path() / ("avalanche-result-fields-test-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

} // namespace

TEST_CASE("every result field is in STATS.h5 and in the JSON summary under its one name") {
  const fs::path dir = scratch();
  // Two sizes at mu = 0 (finite-size scaling), one frictional run with every optional part:
  // series (fluctuations), spectrum, snapshots with contacts, tangential avalanches.
  std::vector<std::string> runs;
  for (const char* n : {"256", "512"}) {
    SyntheticRun c;
    c.mu = 0.0;
    c.n = std::stoll(n);
    c.tangential = false;
    c.events = 3000;
    c.snapshots = false;
    c.spectrum = false;
    runs.push_back(write_synthetic_run((dir / (std::string(n) + ".h5")).string(), c));
  }
  SyntheticRun c;
  c.mu = 0.1;
  c.n = 256;
  c.events = 3000;
  runs.push_back(write_synthetic_run((dir / "mu0.1.h5").string(), c));
  AnalyzeOptions opt;
  opt.mle.bootstrap = 20;
  const AnalysisResult r = analyze_runs(runs, opt);
  REQUIRE(r.groups.size() == 3);
  REQUIRE(r.fss.size() == 1);
  const GroupStats& full = r.groups[2];
  REQUIRE(full.fluct.present);
  REQUIRE(full.has_spectrum);
  REQUIRE(full.has_snapshot);
  REQUIRE(full.snapshot.has_contacts);
  REQUIRE(full.fits.at("S").mle.scanned);
  REQUIRE(full.fits.at("S").mle.tests.size() == 2);

  Collector declared;
  fields::describe(declared, r);
  const fs::path stats = dir / "stats.h5";
  write_stats(r, stats.string());
  const json j = summary_json(r);

  std::set<std::string> in_h5, in_json, expect_h5, expect_json;
  const h5::Handle f = h5::open_file(stats.string());
  {
    const h5::Handle root = h5::open_group(f.get(), "/");
    walk(root.get(), "", in_h5);
  }
  walk(j, json::json_pointer(), in_json);
  expect_h5.insert({"@format", "@format_version"});
  expect_json.insert({"/format", "/format_version"});

  std::map<Kind, int> kinds;
  for (const Field& fd : declared.fields) {
    ++kinds[fd.kind];
    const std::string ptr = fd.pointer.to_string();
    CAPTURE(ptr);
    const bool attribute =
        fd.kind == Kind::scalar || fd.kind == Kind::pair || fd.kind == Kind::strings;
    if (fd.kind != Kind::absent)
      expect_h5.insert(fd.group + (attribute ? "@" : "/") + fd.name);
    const bool bulk = fd.kind == Kind::bulk_array || fd.kind == Kind::bulk_object;
    if (!bulk)
      expect_json.insert(ptr);
    REQUIRE(j.contains(fd.pointer) == !bulk);
    const json& got = bulk ? json() : j.at(fd.pointer);
    switch (fd.kind) {
    case Kind::bulk_object:
      CHECK(is_group(f.get(), fd.group + "/" + fd.name));
      break;
    case Kind::object:
      CHECK((got.is_object() || got.is_array())); // a list is a JSON array
      CHECK(is_group(f.get(), fd.group + "/" + fd.name));
      break;
    case Kind::absent:
      CHECK(got.is_null());
      CHECK_FALSE(h5::exists(f.get(), fd.group + "/" + fd.name));
      break;
    case Kind::array:
      CHECK(got.is_array());
      break;
    case Kind::pair: {
      CHECK((got.is_null() || (got.is_array() && got.size() == 2)));
      const h5::Handle g = h5::open_group(f.get(), fd.group.empty() ? "/" : fd.group);
      CHECK(h5::has_attr(g.get(), fd.name));
      break;
    }
    case Kind::strings:
      CHECK(got.is_array());
      break;
    case Kind::scalar: {
      // The attribute's value is the JSON's (a non-finite number is JSON null, a bool 0/1).
      const h5::Handle g = h5::open_group(f.get(), fd.group.empty() ? "/" : fd.group);
      const auto attrs = h5::read_attributes(g.get());
      REQUIRE(attrs.contains(fd.name));
      const h5::AttrValue& a = attrs.at(fd.name);
      if (fd.value.is_string()) {
        CHECK(std::get<std::string>(a) == fd.value.get<std::string>());
        CHECK(got == fd.value);
      } else if (fd.value.is_number_float()) {
        const double x = fd.value.get<double>();
        if (std::isfinite(x)) {
          CHECK(std::get<double>(a) == x);
          CHECK(got.get<double>() == x);
        } else {
          CHECK(std::isnan(std::get<double>(a)) == std::isnan(x));
          CHECK(got.is_null());
        }
      } else {
        const std::int64_t x = fd.value.is_boolean() ? std::int64_t{fd.value.get<bool>()}
                                                     : fd.value.get<std::int64_t>();
        CHECK(std::get<std::int64_t>(a) == x);
        CHECK(got == fd.value);
      }
      break;
    }
    case Kind::bulk_array:
      break;
    }
  }
  // The walk saw every kind, the bulk arrays and an absent part among them (the mu = 0
  // groups have no spectrum).
  for (Kind k : {Kind::scalar, Kind::pair, Kind::strings, Kind::array, Kind::bulk_array,
                 Kind::object, Kind::bulk_object, Kind::absent})
    CHECK(kinds[k] > 0);
  CHECK(in_h5 == expect_h5);
  CHECK(in_json == expect_json);
  // The names the issue was about: one name for the fitted exponent in both outputs.
  CHECK(in_h5.contains("/groups/g002/fits/S@exponent_mle"));
  CHECK(in_json.contains("/groups/2/fits/S/exponent_mle"));
  CHECK_FALSE(in_h5.contains("/groups/g002/fits/S@tau_mle"));
  fs::remove_all(dir);
}
