/*
 * Tests of policy-files/: the metadata fields as data (flock/policy_fields.h),
 * the atomic file writer (flock/atomic_file.h) and the policy.h5 reader and
 * writer (flock/policy_files.h), black-box through the public headers.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "flock/atomic_file.h"
#include "flock/policy_fields.h"
#include "flock/policy_files.h"

static char work[256];
static char err[8192];

static const char *in_work(const char *name)
{
    static char buf[4][512];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", work, name);
    return buf[k];
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Number of entries of the work folder whose name contains ".tmp". */
static int temp_files(void)
{
    char cmd[600];
    FILE *p;
    int n = -1;
    snprintf(cmd, sizeof cmd, "ls -A '%s' | grep -c '\\.tmp'", work);
    p = popen(cmd, "r");
    if (p != NULL) {
        if (fscanf(p, "%d", &n) != 1) n = -1;
        pclose(p);
    }
    return n;
}

static char *read_all(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long size;
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)size + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)size, f), (size_t)size);
    buf[size] = '\0';
    fclose(f);
    *n = (size_t)size;
    return buf;
}

/* A small valid grid: 5 x 4 positions, 4 headings, 3 commands (-10, 0, 10 deg). */
static flock_policy_meta_t small_meta(void)
{
    flock_policy_meta_t m;
    int i;
    memset(&m, 0, sizeof m);
    m.grid.axis[0] = (flock_axis_t){-20.0f, 10.0f, 5, 0};
    m.grid.axis[1] = (flock_axis_t){-15.0f, 10.0f, 4, 0};
    m.grid.axis[2] = (flock_axis_t){0.0f, FLOCK_TWO_PI_F / 4.0f, 4, 1};
    for (i = 3; i < 6; i++) {
        m.grid.axis[i] = (flock_axis_t){-10.0f * FLOCK_DEG_TO_RAD_F, 10.0f * FLOCK_DEG_TO_RAD_F, 3, 0};
    }
    m.cost = (flock_cost_params_t){40.0f, 65.0f, 0.05f};
    m.airspeed_mean_mps = 18.0;
    m.airspeed_sigma_mps = 0.8;
    m.step_s = 2.0;
    m.gravity_mps2 = 9.81;
    m.horizon_k = 4;
    m.samples_np = 2;
    m.mirror = 1;
    m.seed = 0x0123456789ABCDEFull;
    m.config_hash = 0xFEDCBA9876543210ull;
    return m;
}

/* ------------------------------------------------------------------ fields */

static void test_field_list(void **state)
{
    static const char *const names[] = {"a_m", "b_m", "beta_per_m", "slot_bearing_rad", "slot_width_rad", "airspeed_mean_mps", "airspeed_sigma_mps",
                                        "step_s", "gravity_mps2", "horizon_k", "samples_np", "mirror", "seed",
                                        "config_hash", "leader_model", "leader_model_hash"};
    size_t i, j;
    (void)state;
    assert_int_equal(flock_pf_field_count, sizeof names / sizeof names[0]);
    for (i = 0; i < flock_pf_field_count; i++) {
        const flock_pf_field_t *f = &flock_pf_fields[i];
        assert_string_equal(f->name, names[i]);
        assert_ptr_equal(flock_pf_field_find(f->name), f);
        if (!f->in_table) {
            continue;
        }
        /* inside the parameter block of the header, and no two fields overlap */
        assert_true(f->table_offset >= FLOCK_TBL_OFF_A_M && f->table_offset < FLOCK_TBL_OFF_RESERVED1);
        for (j = 0; j < i; j++) {
            if (flock_pf_fields[j].in_table) {
                assert_int_not_equal(flock_pf_fields[j].table_offset, f->table_offset);
            }
        }
    }
    assert_false(flock_pf_field_find("mirror")->in_table);
    /* the slot: in the table, and in policy.h5 only when set (scope Z) */
    assert_true(flock_pf_field_find("slot_width_rad")->in_table);
    assert_true(flock_pf_field_find("slot_width_rad")->zero_absent);
    assert_true(flock_pf_field_find("slot_bearing_rad")->zero_absent);
    assert_false(flock_pf_field_find("a_m")->zero_absent);
    /* the leader command model: in the table, and in policy.h5 only when not uniform (scope Z) */
    assert_true(flock_pf_field_find("leader_model")->in_table && flock_pf_field_find("leader_model")->zero_absent);
    assert_int_equal(flock_pf_field_find("leader_model")->table_offset, FLOCK_TBL_OFF_LEADER_MODEL);
    assert_true(flock_pf_field_find("leader_model_hash")->in_table &&
                flock_pf_field_find("leader_model_hash")->zero_absent);
    assert_int_equal(flock_pf_field_find("leader_model_hash")->table_offset, FLOCK_TBL_OFF_LEADER_MODEL_HASH);
    assert_null(flock_pf_field_find("colour"));
}

static void fmt_f64(double v, const char *want)
{
    char buf[64];
    flock_pf_format_f64(v, buf, sizeof buf);
    assert_string_equal(buf, want);
}

static void fmt_f32(float v, const char *want)
{
    char buf[64];
    flock_pf_format_f32(v, buf, sizeof buf);
    assert_string_equal(buf, want);
}

static void test_format_is_shortest_exact(void **state)
{
    uint64_t x = 0x9E3779B97F4A7C15ull;
    int k;
    (void)state;
    fmt_f64(9.81, "9.81");
    fmt_f64(0.8, "0.8");
    fmt_f64(0.80000000000000016, "0.8000000000000002");
    fmt_f64(18.0, "18");
    fmt_f64(3600.0, "3600");
    fmt_f64(1e-7, "1e-07");
    fmt_f32(0.05f, "0.05");
    fmt_f32(-200.0f, "-200");
    fmt_f32(1e6f, "1000000");
    fmt_f32(30.0f * FLOCK_DEG_TO_RAD_F, "0.5235988");
    /* any value reads back exactly, in no more digits than %.17g / %.9g */
    for (k = 0; k < 2000; k++) {
        double d;
        float f;
        char buf[64], ref[64];
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        d = (double)(x >> 11) * 0x1.0p-53 * 1000.0 - 500.0;
        f = (float)d;
        flock_pf_format_f64(d, buf, sizeof buf);
        snprintf(ref, sizeof ref, "%.17g", d);
        assert_true(strtod(buf, NULL) == d);
        assert_true(strlen(buf) <= strlen(ref));
        flock_pf_format_f32(f, buf, sizeof buf);
        snprintf(ref, sizeof ref, "%.9g", (double)f);
        assert_true(strtof(buf, NULL) == f);
        assert_true(strlen(buf) <= strlen(ref));
    }
}

static void test_field_values_and_equality(void **state)
{
    flock_policy_meta_t a = small_meta(), b = small_meta();
    const flock_pf_field_t *hash = flock_pf_field_find("config_hash"), *sigma = flock_pf_field_find("airspeed_sigma_mps");
    char buf[64];
    size_t i;
    (void)state;
    for (i = 0; i < flock_pf_field_count; i++) {
        assert_true(flock_pf_field_equal(&flock_pf_fields[i], &a, &b));
    }
    flock_pf_field_format(hash, &a, buf, sizeof buf);
    assert_string_equal(buf, "0xfedcba9876543210");
    flock_pf_field_format(flock_pf_field_find("seed"), &a, buf, sizeof buf);
    assert_string_equal(buf, "81985529216486895");
    assert_true(flock_pf_field_real(flock_pf_field_find("b_m"), &a) == 65.0);
    assert_int_equal(flock_pf_field_uint(flock_pf_field_find("horizon_k"), &a), 4);
    b.airspeed_sigma_mps = 0.80000000000000016;
    assert_false(flock_pf_field_equal(sigma, &a, &b));
    assert_true(flock_pf_field_equal(hash, &a, &b));
}

static void expect_invalid(const flock_policy_meta_t *m, int policy_only_too, const char *message)
{
    assert_int_equal(flock_pf_meta_validate(m, policy_only_too, err, sizeof err), -1);
    if (strstr(err, message) == NULL) {
        fail_msg("message '%s' lacks '%s'", err, message);
    }
}

static void test_validate(void **state)
{
    flock_policy_meta_t m = small_meta(), b;
    (void)state;
    assert_int_equal(flock_pf_meta_validate(&m, 1, err, sizeof err), 0);
    b = m;
    b.airspeed_mean_mps = 250.0;
    expect_invalid(&b, 0, "airspeed_mean_mps = 250 must be in (0, 200] m/s");
    b = m;
    b.airspeed_sigma_mps = 0.0; /* allowed */
    assert_int_equal(flock_pf_meta_validate(&b, 1, err, sizeof err), 0);
    b.airspeed_sigma_mps = -0.1;
    expect_invalid(&b, 0, "airspeed_sigma_mps = -0.1 must be in [0, 200] m/s");
    b = m;
    b.step_s = 0.0 / 0.0;
    expect_invalid(&b, 0, "step_s = ");
    b = m;
    b.gravity_mps2 = 0.0;
    expect_invalid(&b, 0, "gravity_mps2 = 0 must be in (0, 100] m/s^2");
    b = m;
    b.horizon_k = 0;
    expect_invalid(&b, 0, "horizon_k = 0 must be >= 1");
    b = m;
    b.cost.a_m = 70.0f;
    expect_invalid(&b, 0, "cost a_m = 70, b_m = 65, beta_per_m = 0.05: need 0 <= a_m <= b_m");
    b = m;
    b.cost.slot_width_rad = 7.0f; /* wider than 2 pi */
    expect_invalid(&b, 0, "cost slot_bearing_rad = 0, slot_width_rad = 7: need 0 <= slot_width_rad <= 2 pi");
    b.cost.slot_width_rad = 6.2831855f; /* 2 pi in float: the whole annulus, allowed */
    assert_int_equal(flock_pf_meta_validate(&b, 1, err, sizeof err), 0);
    b.cost.slot_width_rad = 0.5f;
    b.cost.slot_bearing_rad = -3.2f;
    expect_invalid(&b, 0, "cost slot_bearing_rad = -3.2, slot_width_rad = 0.5: need");
    b = m;
    b.leader_model = 3; /* 0 uniform, 1 one row, 2 per-command rows */
    expect_invalid(&b, 0, "leader_model = 3 must be an integer in [0, 2]");
    b.leader_model = 2;
    assert_int_equal(flock_pf_meta_validate(&b, 1, err, sizeof err), 0);
    b = m;
    b.mirror = 2; /* policy.h5 only: checked only when asked */
    assert_int_equal(flock_pf_meta_validate(&b, 0, err, sizeof err), 0);
    expect_invalid(&b, 1, "mirror = 2 must be 0 or 1");
    b = m;
    b.grid.axis[2].count = 5; /* no longer spans 2 pi */
    expect_invalid(&b, 0, "grid");
}

static void test_meta_from_table(void **state)
{
    flock_policy_meta_t want = small_meta(), got;
    flock_table_t t;
    size_t i;
    (void)state;
    memset(&t, 0xA5, sizeof t);
    t.grid = want.grid;
    t.cost = want.cost;
    t.airspeed_mean_mps = want.airspeed_mean_mps;
    t.airspeed_sigma_mps = want.airspeed_sigma_mps;
    t.step_s = want.step_s;
    t.gravity_mps2 = want.gravity_mps2;
    t.horizon_k = want.horizon_k;
    t.samples_np = want.samples_np;
    t.seed = want.seed;
    t.config_hash = want.config_hash;
    want.leader_model = 2;
    want.leader_model_hash = 0x0123456789abcdefull;
    t.leader_model = want.leader_model;
    t.leader_model_hash = want.leader_model_hash;
    flock_pf_meta_from_table(&got, &t);
    want.mirror = 0; /* not in a table */
    for (i = 0; i < flock_pf_field_count; i++) {
        assert_true(flock_pf_field_equal(&flock_pf_fields[i], &want, &got));
    }
    assert_int_equal(flock_pf_grid_first_difference(&got.grid, &want.grid), -1);
    got.grid.axis[3].step *= 2.0f;
    assert_int_equal(flock_pf_grid_first_difference(&got.grid, &want.grid), 3);
}

/* ------------------------------------------------------------------ atomic file */

static void write_fd(int fd, const char *text)
{
    assert_int_equal(write(fd, text, strlen(text)), (ssize_t)strlen(text));
}

static void test_atomic_two_writers_one_target(void **state)
{
    flock_atomic_file_t a, b;
    const char *target = in_work("two.txt");
    size_t n;
    char *text;
    int fa, fb;
    (void)state;
    assert_int_equal(flock_atomic_begin(&a, target, &fa, err, sizeof err), 0);
    assert_int_equal(flock_atomic_begin(&b, target, &fb, err, sizeof err), 0);
    assert_string_not_equal(a.temp, b.temp);
    assert_true(strncmp(a.temp, target, strlen(target)) == 0 && strstr(a.temp, ".tmp-") != NULL);
    assert_true(exists(a.temp) && exists(b.temp) && !exists(target));
    write_fd(fa, "first\n");
    write_fd(fb, "second\n");
    assert_int_equal(flock_atomic_commit(&a, err, sizeof err), 0);
    text = read_all(target, &n);
    assert_string_equal(text, "first\n");
    free(text);
    assert_int_equal(flock_atomic_commit(&b, err, sizeof err), 0);
    text = read_all(target, &n);
    assert_string_equal(text, "second\n");
    free(text);
    assert_int_equal(temp_files(), 0);
}

static void test_atomic_abort_and_errors(void **state)
{
    flock_atomic_file_t a;
    const char *target = in_work("keep.txt");
    struct stat st;
    mode_t old;
    size_t n;
    char *text;
    int fd;
    (void)state;
    assert_int_equal(flock_atomic_write(target, "kept\n", 5, err, sizeof err), 0);
    assert_int_equal(flock_atomic_begin(&a, target, &fd, err, sizeof err), 0);
    write_fd(fd, "never\n");
    flock_atomic_abort(&a);
    flock_atomic_abort(&a); /* twice is harmless */
    text = read_all(target, &n);
    assert_string_equal(text, "kept\n");
    free(text);
    assert_int_equal(temp_files(), 0);
    /* the mode a plainly created file gets */
    old = umask(027);
    assert_int_equal(flock_atomic_write(in_work("mode.txt"), "x", 1, err, sizeof err), 0);
    umask(old);
    assert_int_equal(stat(in_work("mode.txt"), &st), 0);
    assert_int_equal(st.st_mode & 0777, 0640);
    /* a folder that does not exist */
    assert_int_equal(flock_atomic_write(in_work("no/such/dir/x.txt"), "x", 1, err, sizeof err), -1);
    assert_non_null(strstr(err, "x.txt: cannot create file (No such file or directory)"));
}

/*
 * In a child: sets the disposition of sig (SIG_DFL or SIG_IGN), optionally
 * flock_atomic_catch_signals(), begins a temporary file, reports its name
 * through the pipe, raises sig, then (if still alive) aborts and exits 7.
 * Returns the wait status; *temp is the name.
 */
static int child_raises(int sig, void (*disposition)(int), int catch_all, char *temp, size_t size)
{
    int pfd[2], status = 0;
    pid_t pid;
    ssize_t got;
    assert_int_equal(pipe(pfd), 0);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        flock_atomic_file_t a;
        close(pfd[0]);
        signal(sig, disposition);
        if (catch_all) {
            flock_atomic_catch_signals();
        }
        if (flock_atomic_begin(&a, in_work("signal.txt"), NULL, err, sizeof err) != 0) {
            _exit(3);
        }
        if (write(pfd[1], a.temp, strlen(a.temp) + 1) < 0) {
            _exit(4);
        }
        raise(sig);
        flock_atomic_abort(&a);
        _exit(7);
    }
    close(pfd[1]);
    got = read(pfd[0], temp, size - 1);
    temp[got > 0 ? got : 0] = '\0';
    close(pfd[0]);
    assert_int_equal(waitpid(pid, &status, 0), pid);
    return status;
}

static void test_atomic_signals_remove_the_temporary_file(void **state)
{
    char temp[FLOCK_ATOMIC_PATH_BYTES];
    int status;
    (void)state;
    /* default action: the handler removes the file, then the signal ends the process */
    status = child_raises(SIGTERM, SIG_DFL, 0, temp, sizeof temp);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
    assert_true(strstr(temp, ".tmp-") != NULL);
    assert_false(exists(temp));
    status = child_raises(SIGINT, SIG_DFL, 0, temp, sizeof temp);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT);
    assert_false(exists(temp));
    /* an ignored SIGINT stays ignored ... */
    status = child_raises(SIGINT, SIG_IGN, 0, temp, sizeof temp);
    assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 7);
    assert_false(exists(temp));
    /* ... unless the program asks for the handler regardless (flockgen) */
    status = child_raises(SIGINT, SIG_IGN, 1, temp, sizeof temp);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT);
    assert_false(exists(temp));
    assert_false(exists(in_work("signal.txt")));
    assert_int_equal(temp_files(), 0);
}

/* ------------------------------------------------------------------ policy.h5 */

#define N_SAMPLES 2u
#define N_CMD 3u

typedef struct contents {
    flock_policy_meta_t meta;
    uint32_t n_states;
    int8_t *f0;
    float *v;
    double follower[N_SAMPLES * N_CMD * 12], leader[N_SAMPLES * N_CMD * 12], airspeed[N_SAMPLES * 2];
    int8_t next[N_SAMPLES * N_CMD];
    uint32_t traj[N_SAMPLES * 6];
    double roll[3][6];
} contents_t;

static void make_contents(contents_t *c)
{
    uint32_t i, idx[FLOCK_DIMS];
    memset(c, 0, sizeof *c);
    c->meta = small_meta();
    assert_int_equal(flock_grid_size(&c->meta.grid, &c->n_states), FLOCK_OK);
    c->f0 = malloc(c->n_states);
    c->v = malloc(c->n_states * sizeof *c->v);
    assert_true(c->f0 != NULL && c->v != NULL);
    for (i = 0; i < c->n_states; i++) {
        flock_grid_unflatten(&c->meta.grid, i, idx);
        c->f0[i] = (int8_t)((int)((i * 7u + idx[1]) % 3u) - 1);
        if (idx[3] == 0 && c->f0[i] < 0) c->f0[i] = 0;
        if (idx[3] == N_CMD - 1 && c->f0[i] > 0) c->f0[i] = 0;
        c->v[i] = 0.25f * (float)i - 3.0f;
    }
    for (i = 0; i < N_SAMPLES * N_CMD * 12; i++) {
        c->follower[i] = 0.5 * i;
        c->leader[i] = -0.25 * i;
    }
    for (i = 0; i < N_SAMPLES * N_CMD; i++) c->next[i] = (int8_t)(i % N_CMD == 0 ? 1 : -1);
    for (i = 0; i < N_SAMPLES * 2; i++) c->airspeed[i] = 17.5 + i;
    for (i = 0; i < N_SAMPLES * 6; i++) c->traj[i] = 3 * i;
    for (i = 0; i < 6; i++) {
        c->roll[0][i] = -0.01 * i;
        c->roll[1][i] = 0.001 * i;
        c->roll[2][i] = 0.01 * i;
    }
}

static void free_contents(contents_t *c)
{
    free(c->f0);
    free(c->v);
}

static void write_policy(const char *path, contents_t *c, const char *format, const char *config)
{
    static const uint32_t roll_count[3] = {2, 1, 2};
    const double *const roll[3] = {c->roll[0], c->roll[1], c->roll[2]};
    flock_pf_samples_t s = {N_SAMPLES, N_CMD, 1, c->follower, c->leader, c->next, c->airspeed, c->traj};
    flock_pf_writer_t *w;
    flock_pf_dataset_t d;
    assert_int_equal(flock_pf_create(&w, path, format, NULL, err, sizeof err), 0);
    assert_non_null(strstr(flock_pf_temp_path(w), ".tmp-"));
    assert_false(exists(path));
    assert_int_equal(flock_pf_write_grid(w, &c->meta.grid, err, sizeof err), 0);
    assert_int_equal(flock_pf_write_params(w, &c->meta, config, err, sizeof err), 0);
    assert_int_equal(flock_pf_write_samples(w, &s, err, sizeof err), 0);
    assert_int_equal(flock_pf_write_roll(w, 0.5, "test data", roll_count, 3, roll, err, sizeof err), 0);
    assert_int_equal(flock_pf_write_group(w, "stages", err, sizeof err), 0);
    assert_int_equal(flock_pf_dataset_create(w, &d, "stages/V1", &c->meta.grid, FLOCK_PF_FLOAT32, 4, err, sizeof err), 0);
    assert_int_equal(flock_pf_dataset_write_all(w, &d, c->v, err, sizeof err), 0);
    flock_pf_dataset_close(&d);
    assert_int_equal(flock_pf_dataset_create(w, &d, "F0", &c->meta.grid, FLOCK_PF_INT8, 4, err, sizeof err), 0);
    assert_int_equal(flock_pf_dataset_write_all(w, &d, c->f0, err, sizeof err), 0);
    flock_pf_dataset_close(&d);
    assert_int_equal(flock_pf_dataset_create(w, &d, "V0", &c->meta.grid, FLOCK_PF_FLOAT32, 0, err, sizeof err), 0);
    assert_int_equal(flock_pf_dataset_write_all(w, &d, c->v, err, sizeof err), 0);
    flock_pf_dataset_close(&d);
    assert_int_equal(flock_pf_commit(w, err, sizeof err), 0);
    assert_true(exists(path));
}

static void test_policy_round_trip(void **state)
{
    const char *path = in_work("policy.h5");
    contents_t c;
    flock_pf_reader_t *r;
    const flock_policy_meta_t *m;
    double follower[N_SAMPLES * N_CMD * 12], leader[N_SAMPLES * N_CMD * 12], airspeed[N_SAMPLES * 2];
    int8_t next[N_SAMPLES * N_CMD], *f0, slice[20];
    uint32_t traj[N_SAMPLES * 6], count = 0, mirrored = 0, i;
    flock_pf_samples_t s = {N_SAMPLES, N_CMD, 0, follower, leader, next, airspeed, traj};
    float *v;
    char *text;
    (void)state;
    make_contents(&c);
    write_policy(path, &c, FLOCK_PF_FORMAT_POLICY, "# config\nseed = 1\n");
    assert_int_equal(temp_files(), 0);

    assert_int_equal(flock_pf_open(&r, path, 0, err, sizeof err), 0);
    assert_string_equal(flock_pf_format(r), FLOCK_PF_FORMAT_POLICY);
    m = flock_pf_meta(r);
    assert_int_equal(flock_pf_grid_first_difference(&m->grid, &c.meta.grid), -1);
    for (i = 0; i < flock_pf_field_count; i++) {
        assert_true(flock_pf_field_equal(&flock_pf_fields[i], m, &c.meta));
    }
    assert_int_equal(flock_pf_read_string(r, "/params", "config", &text, err, sizeof err), 0);
    assert_string_equal(text, "# config\nseed = 1\n");
    free(text);
    assert_int_equal(flock_pf_read_string(r, "/", "flock_version", &text, err, sizeof err), 0);
    assert_string_equal(text, FLOCK_VERSION_STRING);
    free(text);

    f0 = malloc(c.n_states);
    v = malloc(c.n_states * sizeof *v);
    assert_int_equal(flock_pf_read_grid_dataset(r, "F0", FLOCK_PF_INT8, f0, err, sizeof err), 0);
    assert_memory_equal(f0, c.f0, c.n_states);
    assert_int_equal(flock_pf_read_grid_dataset(r, "V0", FLOCK_PF_FLOAT32, v, err, sizeof err), 0);
    assert_memory_equal(v, c.v, c.n_states * sizeof *v);
    assert_int_equal(flock_pf_read_grid_dataset(r, "stages/V1", FLOCK_PF_FLOAT32, v, err, sizeof err), 0);
    assert_memory_equal(v, c.v, c.n_states * sizeof *v);
    for (i = 0; i < c.n_states / 20; i += 7) {
        assert_int_equal(flock_pf_read_slice(r, "F0", FLOCK_PF_INT8, i, slice, err, sizeof err), 0);
        assert_memory_equal(slice, c.f0 + 20 * i, 20);
    }
    free(f0);
    free(v);

    assert_int_equal(flock_pf_read_samples_count(r, &count, &mirrored, err, sizeof err), 0);
    assert_int_equal(count, N_SAMPLES);
    assert_int_equal(mirrored, 1);
    assert_int_equal(flock_pf_read_samples(r, &s, err, sizeof err), 0);
    assert_memory_equal(follower, c.follower, sizeof follower);
    assert_memory_equal(leader, c.leader, sizeof leader);
    assert_memory_equal(next, c.next, sizeof next);
    assert_memory_equal(airspeed, c.airspeed, sizeof airspeed);
    assert_memory_equal(traj, c.traj, sizeof traj);

    assert_int_equal(flock_pf_check_grid_dataset(r, "F9", FLOCK_PF_INT8, err, sizeof err), -1);
    assert_non_null(strstr(err, "policy.h5: dataset /F9 missing"));
    assert_int_equal(flock_pf_read_grid_dataset(r, "V0", FLOCK_PF_INT8, f0 = malloc(c.n_states), err, sizeof err), -1);
    assert_non_null(strstr(err, "/V0 is not an integer dataset"));
    free(f0);
    flock_pf_close(r);
    free_contents(&c);
}

static void test_policy_bytes_are_reproducible(void **state)
{
    contents_t c;
    size_t na, nb;
    char *a, *b;
    (void)state;
    make_contents(&c);
    write_policy(in_work("one.h5"), &c, FLOCK_PF_FORMAT_POLICY, "x = 1\n");
    write_policy(in_work("two.h5"), &c, FLOCK_PF_FORMAT_POLICY, "x = 1\n");
    a = read_all(in_work("one.h5"), &na);
    b = read_all(in_work("two.h5"), &nb);
    assert_int_equal(na, nb);
    assert_memory_equal(a, b, na);
    free(a);
    free(b);
    free_contents(&c);
}

/* 1 if the n bytes at a hold the string needle. */
static int holds(const char *a, size_t n, const char *needle)
{
    const size_t k = strlen(needle);
    size_t i;
    for (i = 0; i + k <= n; i++) {
        if (memcmp(a + i, needle, k) == 0) {
            return 1;
        }
    }
    return 0;
}

/* The slot (scope Z): written and read back when set; without one the file has no trace of it. */
static void test_policy_slot_round_trip(void **state)
{
    contents_t c;
    flock_pf_reader_t *r;
    size_t n, i;
    char *bytes;
    (void)state;
    make_contents(&c);
    write_policy(in_work("annulus.h5"), &c, FLOCK_PF_FORMAT_POLICY, "x = 1\n");
    bytes = read_all(in_work("annulus.h5"), &n);
    assert_false(holds(bytes, n, "slot_"));
    assert_false(holds(bytes, n, "leader_model"));
    assert_true(holds(bytes, n, "beta_per_m"));
    free(bytes);
    assert_int_equal(flock_pf_open(&r, in_work("annulus.h5"), 0, err, sizeof err), 0);
    assert_true(flock_pf_meta(r)->cost.slot_width_rad == 0.0f && flock_pf_meta(r)->cost.slot_bearing_rad == 0.0f);
    flock_pf_close(r);

    c.meta.cost.slot_bearing_rad = -2.5f;
    c.meta.cost.slot_width_rad = 0.75f;
    write_policy(in_work("slot.h5"), &c, FLOCK_PF_FORMAT_POLICY, "x = 1\n");
    bytes = read_all(in_work("slot.h5"), &n);
    assert_true(holds(bytes, n, "slot_bearing_rad") && holds(bytes, n, "slot_width_rad"));
    free(bytes);
    assert_int_equal(flock_pf_open(&r, in_work("slot.h5"), 0, err, sizeof err), 0);
    for (i = 0; i < flock_pf_field_count; i++) {
        assert_true(flock_pf_field_equal(&flock_pf_fields[i], flock_pf_meta(r), &c.meta));
    }
    assert_true(flock_pf_meta(r)->cost.slot_bearing_rad == -2.5f);
    flock_pf_close(r);
    /* an export carries it too (the table has it) */
    write_policy(in_work("slot-export.h5"), &c, FLOCK_PF_FORMAT_TABLE_EXPORT, NULL);
    assert_int_equal(flock_pf_open(&r, in_work("slot-export.h5"), FLOCK_PF_ACCEPT_EXPORT, err, sizeof err), 0);
    assert_true(flock_pf_meta(r)->cost.slot_width_rad == 0.75f);
    flock_pf_close(r);
    /* a slot out of its limits is refused on reading */
    c.meta.cost.slot_width_rad = 7.0f;
    write_policy(in_work("wide.h5"), &c, FLOCK_PF_FORMAT_POLICY, "x = 1\n");
    assert_int_equal(flock_pf_open(&r, in_work("wide.h5"), 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "wide.h5: /params: cost slot_bearing_rad = -2.5, slot_width_rad = 7: need"));
    /* the leader command model (scope Z too): written and read back when not uniform */
    c.meta.cost.slot_width_rad = 0.75f;
    c.meta.leader_model = 1;
    c.meta.leader_model_hash = 0xfedcba9876543210ull;
    write_policy(in_work("leader.h5"), &c, FLOCK_PF_FORMAT_POLICY, "x = 1\n");
    bytes = read_all(in_work("leader.h5"), &n);
    assert_true(holds(bytes, n, "leader_model") && holds(bytes, n, "leader_model_hash"));
    free(bytes);
    assert_int_equal(flock_pf_open(&r, in_work("leader.h5"), 0, err, sizeof err), 0);
    for (i = 0; i < flock_pf_field_count; i++) {
        assert_true(flock_pf_field_equal(&flock_pf_fields[i], flock_pf_meta(r), &c.meta));
    }
    flock_pf_close(r);
    c.meta.leader_model = 3;
    write_policy(in_work("leader3.h5"), &c, FLOCK_PF_FORMAT_POLICY, "x = 1\n");
    assert_int_equal(flock_pf_open(&r, in_work("leader3.h5"), 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "leader_model = 3 must be an integer in [0, 2]"));
    free_contents(&c);
}

static void expect_open_fails(const char *path, unsigned flags, const char *message)
{
    flock_pf_reader_t *r = NULL;
    assert_int_equal(flock_pf_open(&r, path, flags, err, sizeof err), -1);
    assert_null(r);
    if (strstr(err, message) == NULL) {
        fail_msg("message '%s' lacks '%s'", err, message);
    }
}

static void test_policy_reader_rejects(void **state)
{
    contents_t c;
    flock_pf_reader_t *r;
    FILE *f;
    (void)state;
    make_contents(&c);
    /* an export: only with FLOCK_PF_ACCEPT_EXPORT; no policy-only fields */
    write_policy(in_work("export.h5"), &c, FLOCK_PF_FORMAT_TABLE_EXPORT, NULL);
    expect_open_fails(in_work("export.h5"), 0, "export.h5: attribute /format is not \"flock-policy\"");
    assert_int_equal(flock_pf_open(&r, in_work("export.h5"), FLOCK_PF_ACCEPT_EXPORT, err, sizeof err), 0);
    assert_int_equal(flock_pf_meta(r)->mirror, 0);
    assert_int_equal(flock_pf_meta(r)->seed, c.meta.seed);
    flock_pf_close(r);
    /* a parameter out of its limit */
    c.meta.gravity_mps2 = 0.0;
    write_policy(in_work("gravity.h5"), &c, FLOCK_PF_FORMAT_POLICY, "x = 1\n");
    expect_open_fails(in_work("gravity.h5"), 0, "gravity.h5: /params: gravity_mps2 = 0 must be in (0, 100] m/s^2");
    /* not HDF5, missing */
    f = fopen(in_work("text.h5"), "w");
    assert_non_null(f);
    fputs("this is not HDF5\n", f);
    fclose(f);
    expect_open_fails(in_work("text.h5"), 0, "text.h5: not a readable HDF5 file");
    expect_open_fails(in_work("missing.h5"), 0, "missing.h5: not a readable HDF5 file");
    free_contents(&c);
}

static void test_policy_writer_leaves_nothing_on_failure(void **state)
{
    flock_pf_writer_t *w;
    flock_policy_meta_t m = small_meta();
    (void)state;
    assert_int_equal(flock_pf_create(&w, in_work("aborted.h5"), FLOCK_PF_FORMAT_POLICY, NULL, err, sizeof err), 0);
    assert_int_equal(flock_pf_write_grid(w, &m.grid, err, sizeof err), 0);
    assert_int_equal(flock_pf_write_grid(w, &m.grid, err, sizeof err), -1); /* /grid exists */
    assert_non_null(strstr(err, "aborted.h5: cannot create group /grid"));
    flock_pf_abort(w);
    assert_false(exists(in_work("aborted.h5")));
    assert_int_equal(temp_files(), 0);
    assert_int_equal(flock_pf_create(&w, in_work("no/dir/p.h5"), FLOCK_PF_FORMAT_POLICY, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "p.h5: cannot create file"));
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        /* First: the handlers are installed once per process, by its first flock_atomic_begin(),
           so this process must not have begun one before it forks the children. */
        cmocka_unit_test(test_atomic_signals_remove_the_temporary_file),
        cmocka_unit_test(test_field_list),
        cmocka_unit_test(test_format_is_shortest_exact),
        cmocka_unit_test(test_field_values_and_equality),
        cmocka_unit_test(test_validate),
        cmocka_unit_test(test_meta_from_table),
        cmocka_unit_test(test_atomic_two_writers_one_target),
        cmocka_unit_test(test_atomic_abort_and_errors),
        cmocka_unit_test(test_policy_round_trip),
        cmocka_unit_test(test_policy_bytes_are_reproducible),
        cmocka_unit_test(test_policy_slot_round_trip),
        cmocka_unit_test(test_policy_reader_rejects),
        cmocka_unit_test(test_policy_writer_leaves_nothing_on_failure),
    };
    if (argc != 2) {
        fprintf(stderr, "usage: test_policy_files WORK_DIR\n");
        return 2;
    }
    snprintf(work, sizeof work, "%s", argv[1]);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
