/* A fuzz target for every entry point of a generated controller: random finite and
 * non-finite inputs from a seeded generator (xorshift64*), for ASan + UBSan builds.
 *
 *   cc -fsanitize=address,undefined -I GEN fuzz_entry_points.c GEN/controller.c -lm
 *   ./fuzz ITERATIONS SEED
 *
 * GEN holds the generated files and controller.h (examples/realtime_c/generate.py).
 * Checked on every call:
 *   - the status is one of the codes the header lists;
 *   - ARMCTL_OK: every output is finite; a command is inside its limit; the angles of a
 *     plant step or a run are inside the accepted range;
 *   - any other status: the outputs are untouched (a run's rows up to the failure aside).
 * Exits 1 at the first violation (printed), 0 after ITERATIONS rounds; prints how often
 * each entry point returned each status.
 */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "controller.h"

#define ROWS 24 /* the longest run the fuzzer asks for, +1 */
#define NSTATUS 8
#define SENTINEL 12345.678

static unsigned long long state = 88172645463325252ULL;

static unsigned long long next(void)
{
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return state * 2685821657736338717ULL;
}

static double uniform(void) { return (double)(next() >> 11) * (1.0 / 9007199254740992.0); }

/* a value of any kind: in range, near a limit, huge, tiny, negative, NaN, infinite */
static double value(double lo, double hi)
{
    const unsigned k = (unsigned)(next() % 16);
    const double span = isfinite(hi - lo) ? hi - lo : 200.0;
    const double mid = isfinite(lo + hi) ? 0.5 * (lo + hi) : 0.0;
    switch (k) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return pow(10.0, 15.0 + 293.0 * uniform()) * (next() & 1 ? 1.0 : -1.0);
    case 4: return 4.9e-324;
    case 5: return 0.0;
    case 6: return lo - 1e-9 * span;
    case 7: return hi + 1e-9 * span;
    case 8: return mid + 2.0 * span * (uniform() - 0.5);
    default: return mid + 0.5 * span * (uniform() - 0.5); /* mostly inside */
    }
}

/* 1 in `noise` inputs of a round is any value (0: none), drawn per round */
static unsigned long long noise = 0;

static int perturbed(void) { return noise && next() % noise == 0; }

/* an input that is finite and inside its range unless perturbed */
static double mostly(double lo, double hi)
{
    if (perturbed())
        return value(lo, hi);
    return lo + (hi - lo) * (0.25 + 0.5 * uniform());
}

static long count(void)
{
    static const long special[] = {0, -1, -7, LONG_MIN, LONG_MAX};
    if (perturbed())
        return special[next() % 5];
    return 1 + (long)(next() % (ROWS - 1));
}

static double step(void)
{
    static const double special[] = {0.0, -0.001, 1.0000001, 2.0, 1e300, -1e-300, NAN, INFINITY};
    if (perturbed())
        return special[next() % 8];
    return 1e-4 + 0.02 * uniform();
}

static long fails = 0, calls[16][NSTATUS];

static void fail(const char *what, long round)
{
    fprintf(stderr, "round %ld: %s\n", round, what);
    fails++;
}

static int finite_all(const double *x, long n)
{
    long i;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return 0;
    return 1;
}

static int inside(const double *x, const double *lo, const double *hi, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!(x[i] >= lo[i] && x[i] <= hi[i]))
            return 0;
    return 1;
}

static int untouched(const double *x, long n)
{
    long i;
    for (i = 0; i < n; i++)
        if (x[i] != SENTINEL)
            return 0;
    return 1;
}

static void fill(double *x, long n)
{
    long i;
    for (i = 0; i < n; i++)
        x[i] = SENTINEL;
}

static void tally(int fn, int st, long round)
{
    if (st < 0 || st >= NSTATUS) {
        fail("a status the header does not list", round);
        return;
    }
    calls[fn][st]++;
}

static void angles(double *q, const double *lo, const double *hi, int n)
{
    int i;
    for (i = 0; i < n; i++)
        q[i] = mostly(lo[i] + 0.5, hi[i] - 0.5);
}

static void gains(double *g)
{
    int i;
    for (i = 0; i < CTL_NGAINS; i++) {
        g[i] = CTL(gains_default)[i];
        if (perturbed())
            g[i] = value(-fabs(g[i]) - 1.0, fabs(g[i]) + 1.0);
    }
}

int main(int argc, char **argv)
{
    const long rounds = argc > 1 ? atol(argv[1]) : 1000;
    long r;
    static const char *names[] = {"reference", "law", "period", "hold", "plant_input",
        "plant_rhs", "plant_velocity", "plant_momentum", "plant_step", "simulate_sampled",
        "simulate_continuous"};
    if (argc > 2)
        state ^= (unsigned long long)atoll(argv[2]) * 0x9E3779B97F4A7C15ULL;
    for (r = 0; r < rounds; r++) {
        double q[CTL_NQ], q_prev[CTL_NQ], q_hold[CTL_NQ], qm[CTL_N], qd[CTL_N], p[CTL_N];
        double q_d[CTL_N], qd_d[CTL_N], qdd_d[CTL_N], x_c[CTL_M + 1], g[CTL_NGAINS + 1];
        double u[CTL_N], x_next[CTL_M + 1], cmd[CTL_NCMD], v[CTL_N], w[CTL_N];
        double qo[ROWS * CTL_N], po[ROWS * CTL_N], uo[ROWS * CTL_N], xo[ROWS * (CTL_M + 1)];
        unsigned long sat = 0;
        long k, rows, n1, n2;
        double t, Ts, h;
        int i, st;
        static const unsigned long long levels[] = {0, 64, 16, 4};
        noise = levels[next() % 4];
        t = mostly(0.0, 20.0);
        Ts = step();

        angles(q, CTL(measured_lower), CTL(measured_upper), CTL_NQ);
        for (i = 0; i < CTL_NQ; i++) {
            q_prev[i] = perturbed() ? value(-10.0, 10.0) : q[i] + 0.01 * (uniform() - 0.5);
            q_hold[i] = perturbed() ? value(-10.0, 10.0) : q[i];
        }
        angles(qm, CTL(plant_q_lower), CTL(plant_q_upper), CTL_N);
        for (i = 0; i < CTL_N; i++) {
            qd[i] = mostly(-2.0, 2.0);
            p[i] = mostly(-1.0, 1.0);
            q_d[i] = mostly(-1.0, 1.0);
            qd_d[i] = mostly(-1.0, 1.0);
            qdd_d[i] = mostly(-1.0, 1.0);
        }
        for (i = 0; i < CTL_M + 1; i++)
            x_c[i] = mostly(-0.1, 0.1);
        gains(g);

        fill(q_d, CTL_N), fill(qd_d, CTL_N), fill(qdd_d, CTL_N);
        st = CTL(reference)(t, q_d, qd_d, qdd_d);
        tally(0, st, r);
        if (st == ARMCTL_OK && !(finite_all(q_d, CTL_N) && finite_all(qd_d, CTL_N)
                                 && finite_all(qdd_d, CTL_N)))
            fail("reference: OK with a non-finite sample", r);
        if (st != ARMCTL_OK && !(untouched(q_d, CTL_N) && untouched(qdd_d, CTL_N)))
            fail("reference: refused, yet wrote its outputs", r);
        if (st != ARMCTL_OK)
            for (i = 0; i < CTL_N; i++)
                q_d[i] = qd_d[i] = qdd_d[i] = 0.0;
        if (perturbed())
            q_d[next() % CTL_N] = value(-1.0, 1.0);

        fill(u, CTL_N), fill(x_next, CTL_M + 1);
        st = CTL(law)(t, qm, qd, q_d, qd_d, qdd_d, x_c, g, u, x_next);
        tally(1, st, r);
        if (st == ARMCTL_OK && !(finite_all(u, CTL_N) && finite_all(x_next, CTL_M)))
            fail("law: OK with a non-finite torque or state", r);
        if (st != ARMCTL_OK && !(untouched(u, CTL_N) && untouched(x_next, CTL_M + 1)))
            fail("law: refused, yet wrote its outputs", r);

        fill(u, CTL_N), fill(x_next, CTL_M + 1), fill(cmd, CTL_NCMD);
        st = CTL(period)(t, Ts, q, q_prev, q_hold, q_d, qd_d, qdd_d, x_c, g, u, x_next, cmd,
            &sat);
        tally(2, st, r);
        if (st == ARMCTL_OK) {
            if (!(finite_all(u, CTL_N) && finite_all(x_next, CTL_M) && finite_all(cmd, CTL_NCMD)))
                fail("period: OK with a non-finite output", r);
            for (i = 0; i < CTL_NCMD; i++)
                if (fabs(cmd[i]) > CTL(cmd_limits)[i])
                    fail("period: OK with a command beyond its limit", r);
            if (!inside(q, CTL(measured_lower), CTL(measured_upper), CTL_NQ))
                fail("period: OK with a reading out of range", r);
        } else if (!(untouched(u, CTL_N) && untouched(x_next, CTL_M + 1)
                       && untouched(cmd, CTL_NCMD))) {
            fail("period: refused, yet wrote its outputs", r);
        }

        fill(cmd, CTL_NCMD);
        st = CTL(hold)(Ts, q, q_prev, q_hold, cmd);
        tally(3, st, r);
        if (st == ARMCTL_OK) {
            for (i = 0; i < CTL_NCMD; i++)
                if (!(fabs(cmd[i]) <= CTL(cmd_limits)[i]))
                    fail("hold: OK with a command beyond its limit", r);
        } else if (!untouched(cmd, CTL_NCMD)) {
            fail("hold: refused, yet wrote its outputs", r);
        }

        for (i = 0; i < CTL_NCMD; i++)
            cmd[i] = mostly(-CTL(cmd_limits)[i], CTL(cmd_limits)[i]);
        fill(u, CTL_N);
        st = CTL(plant_input)(cmd, u);
        tally(4, st, r);
        if (st == ARMCTL_OK ? !finite_all(u, CTL_N) : !untouched(u, CTL_N))
            fail("plant_input: a non-finite torque, or written while refused", r);
        if (st != ARMCTL_OK)
            for (i = 0; i < CTL_N; i++)
                u[i] = 0.0;

        fill(v, CTL_N), fill(w, CTL_N);
        st = CTL(plant_rhs)(qm, p, u, v, w);
        tally(5, st, r);
        if (st == ARMCTL_OK ? !(finite_all(v, CTL_N) && finite_all(w, CTL_N))
                            : !(untouched(v, CTL_N) && untouched(w, CTL_N)))
            fail("plant_rhs: a non-finite output, or written while refused", r);
        fill(v, CTL_N);
        st = CTL(plant_velocity)(qm, p, v);
        tally(6, st, r);
        if (st == ARMCTL_OK ? !finite_all(v, CTL_N) : !untouched(v, CTL_N))
            fail("plant_velocity: a non-finite output, or written while refused", r);
        fill(v, CTL_N);
        st = CTL(plant_momentum)(qm, qd, v);
        tally(7, st, r);
        if (st == ARMCTL_OK ? !finite_all(v, CTL_N) : !untouched(v, CTL_N))
            fail("plant_momentum: a non-finite output, or written while refused", r);

        {
            double q1[CTL_N], p1[CTL_N];
            long steps = count();
            h = step();
            memcpy(q1, qm, sizeof q1);
            memcpy(p1, p, sizeof p1);
            st = CTL(plant_step)(h, steps, u, q1, p1);
            tally(8, st, r);
            if (st == ARMCTL_OK) {
                if (!(finite_all(q1, CTL_N) && finite_all(p1, CTL_N)))
                    fail("plant_step: OK with a non-finite state", r);
                if (!inside(q1, CTL(plant_q_lower), CTL(plant_q_upper), CTL_N))
                    fail("plant_step: OK with a joint out of range", r);
            } else if (memcmp(q1, qm, sizeof q1) || memcmp(p1, p, sizeof p1)) {
                fail("plant_step: refused, yet changed the state", r);
            }
        }

        n1 = count();
        n2 = count();
        rows = n2 + 1;
        fill(qo, ROWS * CTL_N), fill(po, ROWS * CTL_N), fill(uo, ROWS * CTL_N);
        fill(xo, ROWS * (CTL_M + 1));
        /* a rate of 1/step(): mostly 50-10000 Hz, now and then absurd */
        st = CTL(simulate_sampled)(1.0 / step(), n1, n2, qm, qd, x_c, g, qo, po, xo, uo);
        tally(9, st, r);
        if (st == ARMCTL_OK) {
            if (!(rows <= ROWS && finite_all(qo, rows * CTL_N) && finite_all(po, rows * CTL_N)
                  && finite_all(uo, rows * CTL_N) && finite_all(xo, rows * CTL_M)))
                fail("simulate_sampled: OK with a non-finite row", r);
            for (k = 0; k < rows && k < ROWS; k++)
                if (!inside(qo + k * CTL_N, CTL(plant_q_lower), CTL(plant_q_upper), CTL_N))
                    fail("simulate_sampled: OK with a joint out of range", r);
        }
        n2 = count();
        rows = n2 + 1;
        fill(qo, ROWS * CTL_N), fill(po, ROWS * CTL_N), fill(uo, ROWS * CTL_N);
        fill(xo, ROWS * (CTL_M + 1));
        st = CTL(simulate_continuous)(step(), n2, qm, qd, x_c, g, qo, po, xo, uo);
        tally(10, st, r);
        if (st == ARMCTL_OK) {
            if (!(rows <= ROWS && finite_all(qo, rows * CTL_N) && finite_all(po, rows * CTL_N)
                  && finite_all(uo, rows * CTL_N) && finite_all(xo, rows * CTL_M)))
                fail("simulate_continuous: OK with a non-finite row", r);
            for (k = 0; k < rows && k < ROWS; k++)
                if (!inside(qo + k * CTL_N, CTL(plant_q_lower), CTL(plant_q_upper), CTL_N))
                    fail("simulate_continuous: OK with a joint out of range", r);
        }
        if (fails)
            return 1;
    }
    for (r = 0; r < 11; r++) {
        int s;
        printf("%-20s", names[r]);
        for (s = 0; s < NSTATUS; s++)
            printf(" %7ld", calls[r][s]);
        printf("\n");
    }
    return 0;
}
