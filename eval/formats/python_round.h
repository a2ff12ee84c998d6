// Numbers as the official stats.txt prints them: Python's `str(round(x, ndigits))`
// (docs/METRICS.md): round half to even on the exact binary value, then the shortest repr that
// reads back to the rounded double ("1.0", "11.319", "0.5", "-0.0", "1e+16", "nan", "inf").
#pragma once

#include <string>

namespace rio10 {

// Python's round(x, ndigits) for 0 <= ndigits <= 15: the double nearest to the correctly
// rounded decimal (glibc's printf rounds the exact binary value, half to even, as CPython's
// dtoa does). NaN and infinities pass through.
double PythonRound(double x, int ndigits);

// Python's repr(float)/str(float): shortest round-trip digits; positional notation for
// decimal exponents -4 < e < 16 with at least one digit after the point ("2.0"), else
// scientific with a signed two-digit-minimum exponent ("1e+16", "1.5e-05"); "nan", "inf",
// "-inf".
std::string PythonFloatRepr(double x);

// PythonFloatRepr(PythonRound(x, ndigits)).
std::string PythonRoundRepr(double x, int ndigits);

}  // namespace rio10
