#include "expression.h"

#include <muParser.h>

#include <limits>
#include <numbers>

#include "fp_guard.h"

namespace nigori {

struct Expression::Impl {
    mu::Parser parser;
    double x = 0, y = 0, t = 0;  // the variables muparser reads by address

    explicit Impl(const std::string& text) {
        parser.DefineVar("x", &x);
        parser.DefineVar("y", &y);
        parser.DefineVar("t", &t);
        parser.DefineConst("pi", std::numbers::pi);
        parser.SetExpr(text);
        const FpTrapsOff traps;
        parser.Eval();  // parses now (muparser compiles on the first evaluation)
    }
};

namespace {

std::unique_ptr<Expression::Impl> Parse(const std::string& text) {
    if (text.find_first_not_of(" \t") == std::string::npos)
        throw ExpressionError("the expression is empty", 0);
    try {
        return std::make_unique<Expression::Impl>(text);
    } catch (const mu::Parser::exception_type& e) {
        throw ExpressionError(e.GetMsg(), e.GetPos());
    }
}

}  // namespace

Expression::Expression(const std::string& s) : text(s), impl(Parse(s)) {}
Expression::~Expression() = default;
Expression::Expression(const Expression& other) : text(other.text), impl(Parse(other.text)) {}
Expression& Expression::operator=(const Expression& other) {
    if (this != &other) {
        text = other.text;
        impl = Parse(other.text);
    }
    return *this;
}

Real Expression::operator()(Real x, Real y, Real t) const {
    const FpTrapsOff traps;  // 1/0 gives inf, which the caller checks
    impl->x = x;
    impl->y = y;
    impl->t = t;
    try {
        return static_cast<Real>(impl->parser.Eval());
    } catch (const mu::Parser::exception_type&) {
        return std::numeric_limits<Real>::quiet_NaN();
    }
}

}  // namespace nigori
