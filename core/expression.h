#pragma once
/// A formula of x, y (m) and t (s) with the constant pi, as a case gives it ("0.5 +
/// 0.01*cos(pi*x/2)"), parsed once by muparser (Debian libmuparser-dev) and evaluated many
/// times. Used for the shapes and initial fields of fluid blocks (issue 17).
#include <memory>
#include <stdexcept>
#include <string>

#include "base.h"

namespace nigori {

/// A formula that does not parse: the message and the 0-based position in the text.
class ExpressionError : public std::runtime_error {
  public:
    ExpressionError(const std::string& message, int position)
        : std::runtime_error(message), pos(position) {}
    int Position() const { return pos; }  ///< -1 where the parser gave none

  private:
    int pos;
};

class Expression {
  public:
    /// Parses text; throws ExpressionError for a syntax error or a name other than x, y, t,
    /// pi and muparser's functions (sin, cos, exp, sqrt, abs, min, max, ...).
    explicit Expression(const std::string& text);
    ~Expression();
    Expression(const Expression& other);
    Expression& operator=(const Expression& other);

    /// The value at (x, y, t); NaN or +-inf where the formula is not defined there (a
    /// division by zero). Not thread-safe: one Expression per thread.
    Real operator()(Real x, Real y, Real t = 0) const;

    const std::string& Text() const { return text; }

    struct Impl;  ///< the parser and its variables (expression.cpp)

  private:
    std::string text;
    std::unique_ptr<Impl> impl;
};

}  // namespace nigori
