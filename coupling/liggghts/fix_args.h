// drycoat: reading the arguments of our LIGGGHTS fixes. A value that is not a finite number
// (or an integer) stops the run with the fix style and the keyword named.
#pragma once
#include <liggghts/error.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace drycoat_fix {

inline double number(LAMMPS_NS::Error *error, const std::string &style, const std::string &key, const char *text) {
  char *end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v))
    error->all(FLERR, ("fix " + style + ": " + key + " expects a number, got '" + text + "'").c_str());
  return v;
}

inline long long integer(LAMMPS_NS::Error *error, const std::string &style, const std::string &key, const char *text) {
  char *end = nullptr;
  const long long v = std::strtoll(text, &end, 10);
  if (end == text || *end != '\0')
    error->all(FLERR, ("fix " + style + ": " + key + " expects an integer, got '" + text + "'").c_str());
  return v;
}

inline std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}   // namespace drycoat_fix
