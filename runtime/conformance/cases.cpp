#include "conformance/cases.hpp"

#include <cctype>
#include <set>

#include "cogstereo/error.hpp"

namespace cogstereo::conformance {

const char* checkKindName(CheckKind kind) {
  switch (kind) {
    case CheckKind::Exact:
      return "exact";
    case CheckKind::Tolerance:
      return "tolerance";
    case CheckKind::Reproducible:
      return "reproducible";
  }
  return "?";
}

std::string slug(std::string_view text) {
  std::string out;
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalnum(c))
      out += static_cast<char>(std::tolower(c));
    else if (!out.empty() && out.back() != '_')
      out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

std::vector<ConformanceCase> conformanceCases(const CaseSource& source) {
  std::vector<ConformanceCase> cases;
  addKernelCases(cases);
  addModelCases(cases, source);
  std::set<std::string> names;
  for (const ConformanceCase& c : cases)
    if (!names.insert(c.name).second)
      throw Error(ErrorKind::InvalidArgument, "two conformance cases are named '" + c.name +
                                                  "': kernel case names must stay distinct once slugged");
  return cases;
}

}  // namespace cogstereo::conformance
