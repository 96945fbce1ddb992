// h5util.hpp - small RAII and attribute helpers over the HDF5 C API, for the roll-data
// files (roll_data.cpp; policy.h5 is policy-files/'s part) (internal).
#pragma once

#include <hdf5.h>

#include "flock/atomic_file.h"

#include <cstdint>
#include <string>
#include <vector>

namespace flockgen::h5 {

/// Owns one HDF5 identifier; closes it with H5Idec_ref-equivalent per type.
class Handle {
public:
    Handle() = default;
    explicit Handle(hid_t id) : id_(id) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
    Handle& operator=(Handle&& o) noexcept
    {
        if (this != &o) {
            reset();
            id_ = o.id_;
            o.id_ = -1;
        }
        return *this;
    }
    ~Handle() { reset(); }
    void reset();
    hid_t get() const { return id_; }
    operator hid_t() const { return id_; }
    bool valid() const { return id_ >= 0; }

private:
    hid_t id_ = -1;
};

/// Turns off HDF5's automatic error-stack printing (we report one line).
void quiet();

/// Throws Error(context + ": " + what) if id < 0 (or status < 0).
hid_t check(hid_t id, const std::string& what);
void check_status(herr_t status, const std::string& what);

/// File-creation property list with timestamps off (reproducible bytes).
Handle file_create_plist();

/// A fixed-length ASCII string attribute of the value's length, padded as `pad` says.
void attr_string(hid_t obj, const std::string& name, const std::string& value, H5T_str_t pad = H5T_STR_NULLTERM);
void attr_u32(hid_t obj, const std::string& name, uint32_t value);
void attr_f64(hid_t obj, const std::string& name, double value);

bool has_attr(hid_t obj, const std::string& name);
std::string read_attr_string(hid_t obj, const std::string& name);
double read_attr_f64(hid_t obj, const std::string& name);       // any numeric type
uint64_t read_attr_u64(hid_t obj, const std::string& name);     // any integer type

/// Writes a small contiguous dataset (no filters) of native type `type`.
void write_dataset(hid_t parent, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
                   const void* data);
/// Dims of a dataset.
std::vector<hsize_t> dataset_dims(hid_t dset);

}  // namespace flockgen::h5

namespace flockgen {

/// A temporary sibling file of `target` (flock/atomic_file.h: unique name,
/// removed on SIGINT/SIGTERM) that is renamed onto it by commit() and removed
/// by the destructor otherwise (so a failure leaves nothing). Throws Error if
/// it cannot be created.
class AtomicPath {
public:
    explicit AtomicPath(const std::string& target);
    AtomicPath(const AtomicPath&) = delete;
    AtomicPath& operator=(const AtomicPath&) = delete;
    ~AtomicPath();
    std::string temp() const { return file_.temp; }
    std::string target() const { return file_.target; }
    void commit();

private:
    flock_atomic_file_t file_;
};

}  // namespace flockgen
