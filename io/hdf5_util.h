#pragma once
/// Small RAII and error helpers over the HDF5 C API, shared by the field writer and reader
/// (internal to nigori_io).
#include <fmt/format.h>
#include <hdf5.h>

#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/base.h"

namespace nigori::hdf5 {

/// Turns off HDF5's automatic error-stack printing while alive (errors become exceptions).
class QuietHdf5 {
  public:
    QuietHdf5() {
        H5Eget_auto2(H5E_DEFAULT, &func, &data);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func, data); }
    QuietHdf5(const QuietHdf5&) = delete;
    QuietHdf5& operator=(const QuietHdf5&) = delete;

  private:
    H5E_auto2_t func = nullptr;
    void* data = nullptr;
};

/// The most specific message on HDF5's error stack (then clears it).
inline std::string ErrorMessage() {
    std::string msg;
    H5Ewalk2(
        H5E_DEFAULT, H5E_WALK_UPWARD,
        [](unsigned n, const H5E_error2_t* err, void* out) -> herr_t {
            if (n == 0 && err->desc != nullptr) *static_cast<std::string*>(out) = err->desc;
            return 0;
        },
        &msg);
    H5Eclear2(H5E_DEFAULT);
    return msg.empty() ? "unknown HDF5 error" : msg;
}

[[noreturn]] inline void Throw(const std::string& what) {
    throw std::runtime_error(fmt::format("{}: {}", what, ErrorMessage()));
}

/// Owns an HDF5 identifier and closes it with the matching H5?close.
class Handle {
  public:
    using Closer = herr_t (*)(hid_t);
    Handle(hid_t id, Closer c, const std::string& what) : h(id), close(c) {
        if (h < 0) Throw(what);
    }
    ~Handle() {
        if (h >= 0) close(h);
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    hid_t Get() const { return h; }

  private:
    hid_t h;
    Closer close;
};

inline void Check(herr_t status, const std::string& what) {
    if (status < 0) Throw(what);
}

inline hid_t NativeReal() {
    return std::is_same_v<Real, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT;
}

}  // namespace nigori::hdf5
