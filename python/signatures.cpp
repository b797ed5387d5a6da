// Typed signatures -> docstrings with a __text_signature__ (python/bindings.hpp).
#include <stdexcept>

#include "python/bindings.hpp"

namespace av::python {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  const auto e = s.find_last_not_of(' ');
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

/// Splits at the commas of `s` that are outside brackets and quotes.
std::vector<std::string> split_top(const std::string& s) {
  std::vector<std::string> out;
  int depth = 0;
  char quote = 0;
  std::string cur;
  for (const char c : s) {
    if (quote) {
      quote = c == quote ? 0 : quote;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '[' || c == '(' || c == '{') {
      ++depth;
    } else if (c == ']' || c == ')' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      out.push_back(trim(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  if (!trim(cur).empty())
    out.push_back(trim(cur));
  return out;
}

} // namespace

Signature parse_signature(const std::string& typed) {
  const auto open = typed.find('(');
  const auto close = typed.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open)
    throw std::logic_error("malformed signature: " + typed);
  Signature s;
  s.name = trim(typed.substr(0, open));
  s.params = split_top(typed.substr(open + 1, close - open - 1));
  const auto arrow = typed.find("->", close);
  if (arrow != std::string::npos)
    s.result = trim(typed.substr(arrow + 2));
  return s;
}

std::pair<std::string, std::string> param_name_default(const std::string& param) {
  // "name: type = default", "name = default", "name: type", "name" (a default holds no ':'
  // before its '=' here: the module's defaults are literals).
  const auto eq = param.find(" = ");
  const std::string head = eq == std::string::npos ? param : param.substr(0, eq);
  const std::string def = eq == std::string::npos ? std::string() : trim(param.substr(eq + 3));
  const auto colon = head.find(':');
  return {trim(colon == std::string::npos ? head : head.substr(0, colon)), def};
}

std::string signed_doc(const std::string& typed, const std::string& doc) {
  const Signature s = parse_signature(typed);
  std::string text = s.name + "(";
  bool slash = false; // a "/" of its own: self is positional-only with what precedes it
  for (const std::string& p : s.params)
    slash = slash || p == "/";
  for (std::size_t k = 0; k < s.params.size(); ++k) {
    const auto [name, def] = param_name_default(s.params[k]);
    if (k)
      text += ", ";
    if (k == 0 && name == "self")
      text +=
          slash ? "self"
                : "self, /"; // not $self: pybind11 functions have a __self__, inspect would drop it
    else
      text += def.empty() ? name : name + "=" + def;
  }
  return text + ")\n--\n\n" + typed + "\n\n" + doc;
}

void check_signature(const std::string& typed, const std::vector<std::string>& args) {
  const Signature s = parse_signature(typed);
  std::vector<std::string> want;
  for (const std::string& a : args)
    if (!a.empty())
      want.push_back(a);
  std::vector<std::string> have;
  bool positional_only = false;
  for (std::size_t k = 0; k < s.params.size(); ++k) {
    const auto [name, def] = param_name_default(s.params[k]);
    if (k == 0 && name == "self")
      continue;
    if (name == "/") {
      positional_only = true;
      continue;
    }
    if (name.starts_with("*") && name.size() > 1)
      continue; // *args, **kwargs: py::args / py::kwargs parameters, no py::arg
    have.push_back(def.empty() ? name : name + "=" + def);
  }
  // Without py::arg, pybind11 names the parameters arg0, arg1, ...: the signature must then
  // say they are positional only.
  if (want.empty() && (have.empty() || positional_only))
    return;
  if (have != want) {
    std::string w;
    for (const std::string& a : want)
      w += (w.empty() ? "" : ", ") + a;
    throw std::logic_error("avalanche module: the signature " + typed +
                           " does not match its py::arg list (" + w + ")");
  }
}

} // namespace av::python
