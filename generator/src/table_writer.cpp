// table_writer.cpp - policy table writer (see table_writer.hpp, docs/table-format.md).
#include "flockgen/table_writer.hpp"

#include <hdf5.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "flock/crc32.h"
#include "flock/table.h"
#include "flockgen/error.hpp"
#include "table_codec2.hpp"

namespace flockgen {
namespace {

void put32(std::vector<uint8_t>& out, std::size_t at, uint32_t v)
{
    for (int i = 0; i < 4; ++i) {
        out[at + static_cast<std::size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
    }
}

void put64(std::vector<uint8_t>& out, std::size_t at, uint64_t v)
{
    put32(out, at, static_cast<uint32_t>(v));
    put32(out, at + 4, static_cast<uint32_t>(v >> 32));
}

void put_f32(std::vector<uint8_t>& out, std::size_t at, float f)
{
    uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    put32(out, at, u);
}

void put_f64(std::vector<uint8_t>& out, std::size_t at, double d)
{
    uint64_t u;
    std::memcpy(&u, &d, sizeof u);
    put64(out, at, u);
}

// One slice record before serialisation: the code bytes and the code
// positions of rows R, 2R, ... (the checkpoints).
struct RecordCode {
    std::vector<uint8_t> code;
    std::vector<uint32_t> checkpoints;
    std::vector<uint8_t> head;   // codec 2: before the checkpoints (action set, groups)
    uint32_t decisions = 0;      // codec 2: decisions of the costliest group
};

// Codec 2 (table_codec2.cpp): the record's head, its group offsets as the checkpoints, its code.
RecordCode encode_slice_edge(const int8_t* s, uint32_t n1, uint32_t n2, const TableCodecOptions& opt)
{
    codec2::SliceCode c = codec2::encode_slice(s, n1, n2, opt.decision_budget);
    RecordCode rc;
    rc.code = std::move(c.code);
    rc.checkpoints = std::move(c.offsets);
    rc.head = std::move(c.head);
    rc.decisions = c.max_decisions;
    return rc;
}

uint8_t token(uint32_t kind, uint32_t len)
{
    return static_cast<uint8_t>((kind << FLOCK_TBL_TOKEN_KIND_SHIFT) | len);
}

// Encodes one n1 x n2 slice (z1 fastest).
RecordCode encode_slice(const int8_t* s, uint32_t n1, uint32_t n2, const TableCodecOptions& opt)
{
    RecordCode rc;
    const uint32_t r = opt.checkpoint_rows;
    uint32_t j = 0;
    while (j < n2) {
        if (j > 0 && j % r == 0) {
            rc.checkpoints.push_back(static_cast<uint32_t>(rc.code.size()));
        }
        if (opt.copy_rows && j > 0 && j % r != 0 &&
            std::memcmp(s + std::size_t{j} * n1, s + std::size_t{j - 1} * n1, n1) == 0) {
            // Rows j, j+1, ... equal to row j-1: one token, not crossing a checkpoint row.
            uint32_t len = 1;
            while (j + len < n2 && (j + len) % r != 0 && len < FLOCK_TBL_TOKEN_MAX_LEN &&
                   std::memcmp(s + std::size_t{j + len} * n1, s + std::size_t{j - 1} * n1, n1) == 0) {
                ++len;
            }
            rc.code.push_back(token(FLOCK_TBL_KIND_COPY, len));
            j += len;
            continue;
        }
        const int8_t* row = s + std::size_t{j} * n1;
        uint32_t i = 0;
        while (i < n1) {
            uint32_t e = i + 1;
            while (e < n1 && row[e] == row[i]) {
                ++e;
            }
            const uint32_t kind = static_cast<uint32_t>(row[i] + 1);
            if (e == n1) {
                rc.code.push_back(token(kind, 0));  // the rest of the row
            } else {
                uint32_t len = e - i;
                while (len > FLOCK_TBL_TOKEN_MAX_LEN) {
                    rc.code.push_back(token(kind, FLOCK_TBL_TOKEN_MAX_LEN));
                    len -= FLOCK_TBL_TOKEN_MAX_LEN;
                }
                rc.code.push_back(token(kind, len));
            }
            i = e;
        }
        ++j;
    }
    return rc;
}

std::string state_text(const flock_grid_t& grid, std::size_t flat)
{
    uint32_t idx[FLOCK_DIMS];
    std::string out = "flat index " + std::to_string(flat);
    if (flock_grid_unflatten(&grid, static_cast<uint32_t>(flat), idx) == FLOCK_OK) {
        out += " (i1..i6 =";
        for (uint32_t v : idx) {
            out += " " + std::to_string(v);
        }
        out += ")";
    }
    return out;
}

}  // namespace

TableWriter::TableWriter(TableCodecOptions options) : options_(options)
{
    if (options_.checkpoint_rows < 1 || options_.checkpoint_rows > FLOCK_TBL_MAX_CHECKPOINT_ROWS) {
        throw Error("table writer: checkpoint_rows must be in 1.." +
                                    std::to_string(FLOCK_TBL_MAX_CHECKPOINT_ROWS));
    }
    if (options_.codec != FLOCK_TBL_CODEC_ROWRUN && options_.codec != FLOCK_TBL_CODEC_EDGE) {
        throw Error("table writer: codec must be 1 (row runs) or 2 (edge model + range coder)");
    }
    if (options_.decision_budget < 1 || options_.decision_budget > FLOCK_TBL_C2_MAX_BUDGET) {
        throw Error("table writer: decision_budget must be in 1.." + std::to_string(FLOCK_TBL_C2_MAX_BUDGET));
    }
}

std::vector<uint8_t> TableWriter::encode(const TableMeta& meta, const std::vector<int8_t>& f0) const
{
    return encode(meta, f0.data(), f0.size());
}

std::vector<uint8_t> TableWriter::encode(const TableMeta& meta, const int8_t* f0, std::size_t count) const
{
    uint32_t n_states = 0;
    if (flock_grid_size(&meta.grid, &n_states) != FLOCK_OK) {
        throw Error("table writer: invalid grid");
    }
    if (flock_cost_params_validate(&meta.cost) != FLOCK_OK) {
        throw Error("table writer: invalid cost parameters (a_m, b_m, beta_per_m)");
    }
    if (count != n_states || f0 == nullptr) {
        throw Error("table writer: F0 has " + std::to_string(count) +
                                    " values, the grid has " + std::to_string(n_states) + " states");
    }
    const uint32_t n1 = meta.grid.axis[FLOCK_Z1].count;
    const uint32_t n2 = meta.grid.axis[FLOCK_Z2].count;
    const uint32_t n3 = meta.grid.axis[FLOCK_Z3].count;
    const uint32_t n4 = meta.grid.axis[FLOCK_Z4].count;
    const std::size_t slice_states = std::size_t{n1} * n2;
    const uint32_t slice_count = static_cast<uint32_t>(n_states / slice_states);
    for (std::size_t f = 0; f < count; ++f) {
        const int8_t v = f0[f];
        const uint32_t i4 = static_cast<uint32_t>((f / slice_states / n3) % n4);
        if (v < -1 || v > 1) {
            throw Error("table writer: F0 value " + std::to_string(v) + " at " +
                                        state_text(meta.grid, f) + " is not -1, 0 or +1");
        }
        if ((i4 == 0 && v < 0) || (i4 == n4 - 1 && v > 0)) {
            throw Error("table writer: F0 value " + std::to_string(v) + " at " +
                                        state_text(meta.grid, f) + " leaves the roll-command axis");
        }
    }

    // Records, deduplicated by their code (equal code <=> equal slice).
    std::vector<RecordCode> records;
    std::vector<uint32_t> slice_ids(slice_count);
    std::unordered_map<std::string, uint32_t> seen;
    bool wide_ckpt = false;
    const bool edge = options_.codec == FLOCK_TBL_CODEC_EDGE;
    uint32_t max_decisions = 1;
    for (uint32_t s = 0; s < slice_count; ++s) {
        RecordCode rc = edge ? encode_slice_edge(f0 + s * slice_states, n1, n2, options_)
                             : encode_slice(f0 + s * slice_states, n1, n2, options_);
        if (options_.dedup_slices) {
            std::string key(rc.head.begin(), rc.head.end());  // codec 2: head (group rows) + code
            key.append(rc.code.begin(), rc.code.end());
            for (uint32_t c : edge ? rc.checkpoints : std::vector<uint32_t>{}) {
                key.append(reinterpret_cast<const char*>(&c), sizeof c);
            }
            auto it = seen.find(key);
            if (it != seen.end()) {
                slice_ids[s] = it->second;
                continue;
            }
            seen.emplace(std::move(key), static_cast<uint32_t>(records.size()));
        }
        slice_ids[s] = static_cast<uint32_t>(records.size());
        if (rc.code.size() > 0xFFFFu) {
            wide_ckpt = true;
        }
        max_decisions = std::max(max_decisions, rc.decisions);
        records.push_back(std::move(rc));
    }
    const uint32_t record_count = static_cast<uint32_t>(records.size());
    const uint32_t id_bytes = record_count <= 65536u && !options_.wide_fields ? 2u : 4u;
    const uint32_t ckpt_bytes = wide_ckpt || options_.wide_fields ? 4u : 2u;

    // Layout.
    const uint64_t sidx_bytes = (uint64_t{slice_count} * id_bytes + 3u) & ~uint64_t{3};
    const uint64_t rio = FLOCK_TBL_HEADER_BYTES + sidx_bytes;
    const uint64_t po = rio + 4u * (uint64_t{record_count} + 1u);
    std::vector<uint32_t> rec_off(record_count + 1u);
    uint64_t payload = 0;
    for (uint32_t u = 0; u < record_count; ++u) {
        rec_off[u] = static_cast<uint32_t>(payload);
        payload += records[u].head.size() + records[u].checkpoints.size() * ckpt_bytes + records[u].code.size();
        if (payload > 0xFFFFFFFFu) {
            break;
        }
    }
    const uint64_t file_bytes = po + payload + FLOCK_TBL_CRC_BYTES;
    if (file_bytes > 0xFFFFFFFFu) {
        throw Error("table writer: table would exceed 4 GiB");
    }
    rec_off[record_count] = static_cast<uint32_t>(payload);

    std::vector<uint8_t> out(static_cast<std::size_t>(file_bytes), 0);
    static const uint8_t magic[FLOCK_TBL_MAGIC_BYTES] = {
        FLOCK_TBL_MAGIC_0, FLOCK_TBL_MAGIC_1, FLOCK_TBL_MAGIC_2, FLOCK_TBL_MAGIC_3,
        FLOCK_TBL_MAGIC_4, FLOCK_TBL_MAGIC_5, FLOCK_TBL_MAGIC_6, FLOCK_TBL_MAGIC_7};
    std::memcpy(out.data(), magic, sizeof magic);
    put32(out, FLOCK_TBL_OFF_FORMAT_VERSION, FLOCK_TBL_FORMAT_VERSION);
    put32(out, FLOCK_TBL_OFF_HEADER_BYTES, FLOCK_TBL_HEADER_BYTES);
    put32(out, FLOCK_TBL_OFF_FILE_BYTES, static_cast<uint32_t>(file_bytes));
    put32(out, FLOCK_TBL_OFF_CODEC, options_.codec);
    put32(out, FLOCK_TBL_OFF_FLAGS, 0);
    // Codec 2: the field holds B, the most decisions any lookup decodes.
    put32(out, FLOCK_TBL_OFF_CHECKPOINT_ROWS, edge ? max_decisions : options_.checkpoint_rows);
    put32(out, FLOCK_TBL_OFF_CKPT_BYTES, ckpt_bytes);
    put32(out, FLOCK_TBL_OFF_ID_BYTES, id_bytes);
    put32(out, FLOCK_TBL_OFF_SLICE_COUNT, slice_count);
    put32(out, FLOCK_TBL_OFF_RECORD_COUNT, record_count);
    put32(out, FLOCK_TBL_OFF_SLICE_INDEX_OFFSET, FLOCK_TBL_HEADER_BYTES);
    put32(out, FLOCK_TBL_OFF_RECORD_INDEX_OFFSET, static_cast<uint32_t>(rio));
    put32(out, FLOCK_TBL_OFF_PAYLOAD_OFFSET, static_cast<uint32_t>(po));
    put32(out, FLOCK_TBL_OFF_PAYLOAD_BYTES, static_cast<uint32_t>(payload));
    for (uint32_t i = 0; i < FLOCK_DIMS; ++i) {
        const std::size_t a = FLOCK_TBL_OFF_GRID + i * FLOCK_TBL_GRID_AXIS_BYTES;
        put_f32(out, a, meta.grid.axis[i].first);
        put_f32(out, a + 4, meta.grid.axis[i].step);
        put32(out, a + 8, meta.grid.axis[i].count);
        put32(out, a + 12, meta.grid.axis[i].wraps);
    }
    put_f32(out, FLOCK_TBL_OFF_A_M, meta.cost.a_m);
    put_f32(out, FLOCK_TBL_OFF_B_M, meta.cost.b_m);
    put_f32(out, FLOCK_TBL_OFF_BETA_PER_M, meta.cost.beta_per_m);
    put32(out, FLOCK_TBL_OFF_HORIZON_K, meta.horizon_k);
    put_f64(out, FLOCK_TBL_OFF_AIRSPEED_MEAN_MPS, meta.airspeed_mean_mps);
    put_f64(out, FLOCK_TBL_OFF_AIRSPEED_SIGMA_MPS, meta.airspeed_sigma_mps);
    put_f64(out, FLOCK_TBL_OFF_STEP_S, meta.step_s);
    put_f64(out, FLOCK_TBL_OFF_GRAVITY_MPS2, meta.gravity_mps2);
    put32(out, FLOCK_TBL_OFF_SAMPLES_NP, meta.samples_np);
    put64(out, FLOCK_TBL_OFF_SEED, meta.seed);
    put64(out, FLOCK_TBL_OFF_CONFIG_HASH, meta.config_hash);

    for (uint32_t s = 0; s < slice_count; ++s) {
        const std::size_t at = FLOCK_TBL_HEADER_BYTES + std::size_t{s} * id_bytes;
        if (id_bytes == 2) {
            out[at] = static_cast<uint8_t>(slice_ids[s]);
            out[at + 1] = static_cast<uint8_t>(slice_ids[s] >> 8);
        } else {
            put32(out, at, slice_ids[s]);
        }
    }
    for (uint32_t u = 0; u <= record_count; ++u) {
        put32(out, static_cast<std::size_t>(rio) + 4u * std::size_t{u}, rec_off[u]);
    }
    for (uint32_t u = 0; u < record_count; ++u) {
        std::size_t at = static_cast<std::size_t>(po) + rec_off[u];
        if (!records[u].head.empty()) {  // codec 2
            std::memcpy(out.data() + at, records[u].head.data(), records[u].head.size());
            at += records[u].head.size();
        }
        for (uint32_t c : records[u].checkpoints) {
            out[at] = static_cast<uint8_t>(c);
            out[at + 1] = static_cast<uint8_t>(c >> 8);
            if (ckpt_bytes == 4) {
                out[at + 2] = static_cast<uint8_t>(c >> 16);
                out[at + 3] = static_cast<uint8_t>(c >> 24);
            }
            at += ckpt_bytes;
        }
        std::memcpy(out.data() + at, records[u].code.data(), records[u].code.size());
    }

    // CRC: the runtime's, cross-checked with zlib's.
    const std::size_t crc_len = out.size() - FLOCK_TBL_CRC_BYTES;
    uint32_t crc = 0;
    (void)flock_crc32(&crc, out.data(), crc_len);
    uLong zcrc = crc32(0L, Z_NULL, 0);
    std::size_t done = 0;
    while (done < crc_len) {  // zlib takes uInt lengths
        const std::size_t chunk = std::min<std::size_t>(crc_len - done, 1u << 30);
        zcrc = crc32(zcrc, out.data() + done, static_cast<uInt>(chunk));
        done += chunk;
    }
    if (static_cast<uint32_t>(zcrc) != crc) {
        throw Error("table writer: runtime CRC-32 disagrees with zlib's");
    }
    put32(out, crc_len, crc);

    // Self-check with the runtime's reader.
    flock_table_t table;
    const int st = flock_table_open(&table, out.data(), out.size());
    if (st != FLOCK_OK) {
        throw Error(std::string("table writer: runtime rejects the table: ") + flock_strerror(st));
    }
    if (options_.verify_all) {
        for (uint32_t f = 0; f < n_states; ++f) {
            int8_t a = 9;
            if (flock_table_action(&table, f, &a) != FLOCK_OK || a != f0[f]) {
                throw Error("table writer: table decodes " + std::to_string(a) + " at " +
                                         state_text(meta.grid, f) + ", F0 holds " + std::to_string(f0[f]));
            }
        }
    }
    return out;
}

// ---------------------------------------------------------------- policy.h5

namespace {

// Closes an HDF5 handle on scope exit.
class H5Handle {
public:
    H5Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    ~H5Handle()
    {
        if (id_ >= 0) {
            close_(id_);
        }
    }
    H5Handle(const H5Handle&) = delete;
    H5Handle& operator=(const H5Handle&) = delete;
    hid_t get() const { return id_; }
    bool ok() const { return id_ >= 0; }

private:
    hid_t id_;
    herr_t (*close_)(hid_t);
};

class H5Reader {
public:
    explicit H5Reader(std::string path) : path_(std::move(path)) {}

    [[noreturn]] void fail(const std::string& what) const
    {
        throw Error(path_ + ": " + what);
    }

    // Reads a numeric attribute of n elements, converted to the memory type.
    void attr(hid_t obj, const char* obj_name, const char* name, hid_t mem_type, void* buf,
              hssize_t n) const
    {
        if (H5Aexists(obj, name) <= 0) {
            fail(std::string("missing attribute ") + obj_name + "/" + name);
        }
        H5Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
        H5Handle sp(a.ok() ? H5Aget_space(a.get()) : -1, H5Sclose);
        if (!sp.ok() || H5Sget_simple_extent_npoints(sp.get()) != n) {
            fail(std::string("attribute ") + obj_name + "/" + name + " must have " + std::to_string(n) +
                 " element(s)");
        }
        H5Handle ft(H5Aget_type(a.get()), H5Tclose);
        const H5T_class_t cls = H5Tget_class(ft.get());
        if (cls != H5T_INTEGER && cls != H5T_FLOAT) {
            fail(std::string("attribute ") + obj_name + "/" + name + " is not numeric");
        }
        if (H5Aread(a.get(), mem_type, buf) < 0) {
            fail(std::string("cannot read attribute ") + obj_name + "/" + name);
        }
    }

    std::string string_attr(hid_t obj, const char* name) const
    {
        if (H5Aexists(obj, name) <= 0) {
            fail(std::string("missing attribute /") + name);
        }
        H5Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
        H5Handle ft(H5Aget_type(a.get()), H5Tclose);
        if (H5Tget_class(ft.get()) != H5T_STRING) {
            fail(std::string("attribute /") + name + " is not a string");
        }
        if (H5Tis_variable_str(ft.get()) > 0) {
            H5Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
            H5Tset_size(mt.get(), H5T_VARIABLE);
            char* s = nullptr;
            if (H5Aread(a.get(), mt.get(), &s) < 0 || s == nullptr) {
                fail(std::string("cannot read attribute /") + name);
            }
            std::string out(s);
            H5free_memory(s);
            return out;
        }
        // Fixed length: read in the file's own string type (its character set and padding).
        const std::size_t n = H5Tget_size(ft.get());
        std::vector<char> buf(n + 1, '\0');
        if (H5Aread(a.get(), ft.get(), buf.data()) < 0) {
            fail(std::string("cannot read attribute /") + name);
        }
        return std::string(buf.data());
    }

private:
    std::string path_;
};

}  // namespace

namespace {

// Opens a policy.h5 and checks its format attributes.
hid_t open_policy(const H5Reader& rd, const std::string& h5_path)
{
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by exceptions
    if (H5Fis_hdf5(h5_path.c_str()) <= 0) {
        rd.fail("not a readable HDF5 file");
    }
    const hid_t file = H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) {
        rd.fail("cannot open as HDF5");
    }
    return file;
}

TableMeta read_meta(const H5Reader& rd, hid_t file)
{
    if (rd.string_attr(file, "format") != "flock-policy") {
        rd.fail("attribute /format is not \"flock-policy\"");
    }
    uint32_t version = 0;
    rd.attr(file, "", "format_version", H5T_NATIVE_UINT32, &version, 1);
    if (version != 1) {
        rd.fail("unsupported policy.h5 format_version " + std::to_string(version) + " (expected 1)");
    }
    TableMeta m;
    {
        if (H5Lexists(file, "grid", H5P_DEFAULT) <= 0) {
            rd.fail("missing group /grid");
        }
        H5Handle g(H5Gopen2(file, "grid", H5P_DEFAULT), H5Gclose);
        float first[FLOCK_DIMS], step[FLOCK_DIMS];
        uint32_t count[FLOCK_DIMS], wraps[FLOCK_DIMS];
        rd.attr(g.get(), "/grid", "first", H5T_NATIVE_FLOAT, first, FLOCK_DIMS);
        rd.attr(g.get(), "/grid", "step", H5T_NATIVE_FLOAT, step, FLOCK_DIMS);
        rd.attr(g.get(), "/grid", "count", H5T_NATIVE_UINT32, count, FLOCK_DIMS);
        rd.attr(g.get(), "/grid", "wraps", H5T_NATIVE_UINT32, wraps, FLOCK_DIMS);
        for (int i = 0; i < FLOCK_DIMS; ++i) {
            m.grid.axis[i] = flock_axis_t{first[i], step[i], count[i], wraps[i]};
        }
        if (flock_grid_validate(&m.grid) != FLOCK_OK) {
            rd.fail("/grid does not describe a valid grid");
        }
    }
    if (H5Lexists(file, "params", H5P_DEFAULT) <= 0) {
        rd.fail("missing group /params");
    }
    H5Handle g(H5Gopen2(file, "params", H5P_DEFAULT), H5Gclose);
    rd.attr(g.get(), "/params", "a_m", H5T_NATIVE_FLOAT, &m.cost.a_m, 1);
    rd.attr(g.get(), "/params", "b_m", H5T_NATIVE_FLOAT, &m.cost.b_m, 1);
    rd.attr(g.get(), "/params", "beta_per_m", H5T_NATIVE_FLOAT, &m.cost.beta_per_m, 1);
    rd.attr(g.get(), "/params", "airspeed_mean_mps", H5T_NATIVE_DOUBLE, &m.airspeed_mean_mps, 1);
    rd.attr(g.get(), "/params", "airspeed_sigma_mps", H5T_NATIVE_DOUBLE, &m.airspeed_sigma_mps, 1);
    rd.attr(g.get(), "/params", "step_s", H5T_NATIVE_DOUBLE, &m.step_s, 1);
    rd.attr(g.get(), "/params", "gravity_mps2", H5T_NATIVE_DOUBLE, &m.gravity_mps2, 1);
    rd.attr(g.get(), "/params", "horizon_k", H5T_NATIVE_UINT32, &m.horizon_k, 1);
    rd.attr(g.get(), "/params", "samples_np", H5T_NATIVE_UINT32, &m.samples_np, 1);
    rd.attr(g.get(), "/params", "seed", H5T_NATIVE_UINT64, &m.seed, 1);
    rd.attr(g.get(), "/params", "config_hash", H5T_NATIVE_UINT64, &m.config_hash, 1);
    return m;
}

}  // namespace

TableMeta read_policy_meta(const std::string& h5_path)
{
    H5Reader rd(h5_path);
    H5Handle file(open_policy(rd, h5_path), H5Fclose);
    return read_meta(rd, file.get());
}

PolicyF0 read_policy_f0(const std::string& h5_path)
{
    H5Reader rd(h5_path);
    H5Handle file(open_policy(rd, h5_path), H5Fclose);
    PolicyF0 out;
    out.meta = read_meta(rd, file.get());
    {
        if (H5Lexists(file.get(), "F0", H5P_DEFAULT) <= 0) {
            rd.fail("missing dataset /F0");
        }
        H5Handle d(H5Dopen2(file.get(), "F0", H5P_DEFAULT), H5Dclose);
        H5Handle sp(d.ok() ? H5Dget_space(d.get()) : -1, H5Sclose);
        if (!sp.ok() || H5Sget_simple_extent_ndims(sp.get()) != FLOCK_DIMS) {
            rd.fail("/F0 must have 6 dimensions [n6, n5, n4, n3, n2, n1]");
        }
        hsize_t dims[FLOCK_DIMS];
        H5Sget_simple_extent_dims(sp.get(), dims, nullptr);
        std::size_t n = 1;
        for (int i = 0; i < FLOCK_DIMS; ++i) {
            if (dims[i] != out.meta.grid.axis[FLOCK_DIMS - 1 - i].count) {
                rd.fail("/F0 shape does not match /grid count (dimension " + std::to_string(i) + ")");
            }
            n *= static_cast<std::size_t>(dims[i]);
        }
        H5Handle ft(H5Dget_type(d.get()), H5Tclose);
        if (H5Tget_class(ft.get()) != H5T_INTEGER) {
            rd.fail("/F0 is not an integer dataset");
        }
        out.f0.resize(n);
        if (H5Dread(d.get(), H5T_NATIVE_INT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.f0.data()) < 0) {
            rd.fail("cannot read /F0");
        }
    }
    return out;
}

std::string table_path_for(const std::string& h5_path)
{
    const std::string ext = ".h5";
    if (h5_path.size() > ext.size() && h5_path.compare(h5_path.size() - ext.size(), ext.size(), ext) == 0) {
        return h5_path.substr(0, h5_path.size() - ext.size()) + FLOCK_TABLE_FILE_EXT;
    }
    return h5_path + FLOCK_TABLE_FILE_EXT;
}

void write_table_file(const std::string& path, const std::vector<uint8_t>& bytes)
{
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) {
            throw Error(tmp + ": cannot create file");
        }
        f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
        f.flush();
        if (!f) {
            f.close();
            std::remove(tmp.c_str());
            throw Error(tmp + ": write failed");
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw Error(path + ": cannot rename the finished table into place");
    }
}

std::vector<uint8_t> read_file_bytes(const std::string& path)
{
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f) {
        throw Error(path + ": cannot open");
    }
    const std::streamoff n = f.tellg();
    if (n < 0) {
        throw Error(path + ": cannot size");
    }
    std::vector<uint8_t> out(static_cast<std::size_t>(n));
    f.seekg(0);
    f.read(reinterpret_cast<char*>(out.data()), n);
    if (!f) {
        throw Error(path + ": read failed");
    }
    return out;
}

std::size_t pack_policy(const std::string& h5_path, const std::string& table_path,
                        const TableCodecOptions& options)
{
    const PolicyF0 policy = read_policy_f0(h5_path);
    const std::vector<uint8_t> bytes = TableWriter(options).encode(policy.meta, policy.f0);
    write_table_file(table_path, bytes);
    return bytes.size();
}

}  // namespace flockgen
