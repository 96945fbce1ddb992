// h5util.cpp - see h5util.hpp.
#include "h5util.hpp"

#include "flockgen/error.hpp"

namespace flockgen::h5 {

void Handle::reset()
{
    if (id_ >= 0) {
        switch (H5Iget_type(id_)) {
        case H5I_FILE: H5Fclose(id_); break;
        case H5I_GROUP: H5Gclose(id_); break;
        case H5I_DATASET: H5Dclose(id_); break;
        case H5I_DATASPACE: H5Sclose(id_); break;
        case H5I_DATATYPE: H5Tclose(id_); break;
        case H5I_ATTR: H5Aclose(id_); break;
        case H5I_GENPROP_LST: H5Pclose(id_); break;
        default: break;
        }
    }
    id_ = -1;
}

void quiet() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

hid_t check(hid_t id, const std::string& what)
{
    if (id < 0) throw Error(what);
    return id;
}

void check_status(herr_t status, const std::string& what)
{
    if (status < 0) throw Error(what);
}

Handle file_create_plist()
{
    Handle p(check(H5Pcreate(H5P_FILE_CREATE), "HDF5: H5Pcreate failed"));
    check_status(H5Pset_obj_track_times(p, 0), "HDF5: H5Pset_obj_track_times failed");
    return p;
}

namespace {

void attr_write(hid_t obj, const std::string& name, hid_t type, hid_t space, const void* data)
{
    Handle a(check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                   "HDF5: cannot create attribute " + name));
    check_status(H5Awrite(a, type, data), "HDF5: cannot write attribute " + name);
}

void attr_scalar(hid_t obj, const std::string& name, hid_t type, const void* v)
{
    Handle s(check(H5Screate(H5S_SCALAR), "HDF5: H5Screate failed"));
    attr_write(obj, name, type, s, v);
}

Handle open_attr(hid_t obj, const std::string& name)
{
    if (H5Aexists(obj, name.c_str()) <= 0) throw Error("attribute '" + name + "' missing");
    return Handle(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "cannot open attribute '" + name + "'"));
}

size_t attr_elements(hid_t a)
{
    Handle s(H5Aget_space(a));
    const hssize_t n = H5Sget_simple_extent_npoints(s);
    return n < 0 ? 0 : static_cast<size_t>(n);
}

}  // namespace

void attr_string(hid_t obj, const std::string& name, const std::string& value, H5T_str_t pad)
{
    Handle t(check(H5Tcopy(H5T_C_S1), "HDF5: H5Tcopy failed"));
    check_status(H5Tset_size(t, value.empty() ? 1 : value.size()), "HDF5: H5Tset_size failed");
    check_status(H5Tset_strpad(t, pad), "HDF5: H5Tset_strpad failed");
    check_status(H5Tset_cset(t, H5T_CSET_ASCII), "HDF5: H5Tset_cset failed");
    std::string v = value;
    if (v.empty()) v.push_back('\0');
    attr_scalar(obj, name, t, v.data());
}
void attr_u32(hid_t obj, const std::string& name, uint32_t v) { attr_scalar(obj, name, H5T_NATIVE_UINT32, &v); }
void attr_f64(hid_t obj, const std::string& name, double v) { attr_scalar(obj, name, H5T_NATIVE_DOUBLE, &v); }

bool has_attr(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

std::string read_attr_string(hid_t obj, const std::string& name)
{
    Handle a = open_attr(obj, name);
    Handle t(H5Aget_type(a));
    if (H5Tget_class(t) != H5T_STRING) throw Error("attribute '" + name + "' is not a string");
    if (H5Tis_variable_str(t) > 0) {
        Handle mt(H5Tcopy(t));
        char* s = nullptr;
        check_status(H5Aread(a, mt, &s), "cannot read attribute '" + name + "'");
        std::string out = s ? s : "";
        H5free_memory(s);
        return out;
    }
    const size_t n = H5Tget_size(t);
    std::vector<char> buf(n + 1, '\0');
    Handle mt(H5Tcopy(t));  // same size and character set as stored
    check_status(H5Aread(a, mt, buf.data()), "cannot read attribute '" + name + "'");
    return std::string(buf.data());
}

double read_attr_f64(hid_t obj, const std::string& name)
{
    Handle a = open_attr(obj, name);
    if (attr_elements(a) != 1) throw Error("attribute '" + name + "' must be a scalar");
    Handle t(H5Aget_type(a));
    const H5T_class_t c = H5Tget_class(t);
    if (c != H5T_FLOAT && c != H5T_INTEGER) throw Error("attribute '" + name + "' is not numeric");
    double v = 0;
    check_status(H5Aread(a, H5T_NATIVE_DOUBLE, &v), "cannot read attribute '" + name + "'");
    return v;
}

uint64_t read_attr_u64(hid_t obj, const std::string& name)
{
    Handle a = open_attr(obj, name);
    if (attr_elements(a) != 1) throw Error("attribute '" + name + "' must be a scalar");
    Handle t(H5Aget_type(a));
    if (H5Tget_class(t) != H5T_INTEGER) throw Error("attribute '" + name + "' is not an integer");
    uint64_t v = 0;
    check_status(H5Aread(a, H5T_NATIVE_UINT64, &v), "cannot read attribute '" + name + "'");
    return v;
}

void write_dataset(hid_t parent, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
                   const void* data)
{
    Handle space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                       "HDF5: cannot create dataspace for " + name));
    Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "HDF5: H5Pcreate failed"));
    check_status(H5Pset_obj_track_times(dcpl, 0), "HDF5: H5Pset_obj_track_times failed");
    Handle d(check(H5Dcreate2(parent, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                   "HDF5: cannot create dataset " + name));
    check_status(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "HDF5: cannot write dataset " + name);
}

std::vector<hsize_t> dataset_dims(hid_t dset)
{
    Handle s(H5Dget_space(dset));
    const int rank = H5Sget_simple_extent_ndims(s);
    if (rank < 0) return {};
    std::vector<hsize_t> dims(static_cast<size_t>(rank));
    H5Sget_simple_extent_dims(s, dims.data(), nullptr);
    return dims;
}

}  // namespace flockgen::h5

namespace flockgen {

AtomicPath::AtomicPath(const std::string& target)
{
    char err[FLOCK_ATOMIC_PATH_BYTES + 256];
    if (flock_atomic_begin(&file_, target.c_str(), nullptr, err, sizeof err) != 0) throw Error::io(err);
}

AtomicPath::~AtomicPath() { flock_atomic_abort(&file_); }

void AtomicPath::commit()
{
    char err[FLOCK_ATOMIC_PATH_BYTES + 256];
    if (flock_atomic_commit(&file_, err, sizeof err) != 0) throw Error::io(err);
}

}  // namespace flockgen
