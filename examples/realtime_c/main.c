/* The generated controller period at a fixed rate against the generated plant.
 *
 *   ./realtime [seconds=3] [rate=1000] [fault_at=-1]
 *
 * fault_at >= 0 makes the encoders read NaN in that period (a fault to be held).
 *
 * Per period k (scheduled start t0 + k Ts, CLOCK_MONOTONIC, clock_nanosleep to it):
 * measure the plant's angles (placed on the arm's joints as the encoders would give
 * them), sample the reference, run CTL(period) (input checks, law, x_c Euler step,
 * commands through the actuation chain, output checks, saturation), reset x_c at the
 * phase switches, then let the plant move for one period under the command
 * (CTL(plant_step)).  A real arm replaces the plant with its drivers: read encoders,
 * CTL(period), write.
 *
 * Any status but ARMCTL_OK (of the reference or the period: a non-finite or out-of-range
 * reading, a bad period or gain, an encoder jump, a non-finite result) latches the hold:
 * from that period on the controller is no longer called and the command is CTL(hold),
 * the safety layer's hold law towards the angles of that instant (zero commands if even
 * that is refused), until the program ends -- a person looks at the arm before it moves
 * again.
 *
 * Prints the periods, the period's compute time (mean / max, microseconds), the wake-up
 * lateness and missed deadlines, and the final tracking error; exits 1 if the controller
 * ever refused (the arm was held).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "controller.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void add_ns(struct timespec *ts, long ns)
{
    ts->tv_nsec += ns;
    while (ts->tv_nsec >= 1000000000L) {
        ts->tv_nsec -= 1000000000L;
        ts->tv_sec += 1;
    }
}

static int all_finite(const double *x, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return 0;
    return 1;
}

/* the model's angles placed on the measured joints; the others keep their values */
static void to_arm(const double *q_model, double *q_arm)
{
    int i;
    for (i = 0; i < CTL_N; i++)
        q_arm[CTL(joint_index)[i]] = q_model[i] - CTL(joint_offset)[i];
}

int main(int argc, char **argv)
{
    const double seconds = argc > 1 ? atof(argv[1]) : 3.0;
    const double rate = argc > 2 ? atof(argv[2]) : 1000.0;
    const long fault_at = argc > 3 ? atol(argv[3]) : -1;
    const double Ts = 1.0 / rate;
    const long periods = (long)(seconds * rate + 0.5);
    const long substeps = CTL_SUBSTEPS;
    double q[CTL_N], p[CTL_N], qd0[CTL_N], u[CTL_N], u_plant[CTL_N];
    double q_d[CTL_N], qd_d[CTL_N], qdd_d[CTL_N];
    double q_arm[CTL_NQ], q_prev[CTL_NQ], q_hold[CTL_NQ], cmd[CTL_NCMD];
    double x_c[CTL_M + 1], x_next[CTL_M + 1];
    double compute_sum = 0.0, compute_max = 0.0, late_max = 0.0, err = 0.0;
    long k, misses = 0, refused = 0, held = 0, saturated_periods = 0;
    int holding = 0;
    struct timespec next;
    int i, r;

    if (!(rate > 0.0) || periods < 1) {
        fprintf(stderr, "usage: %s [seconds] [rate]\n", argv[0]);
        return 2;
    }
    memset(q, 0, sizeof q);
    memset(qd0, 0, sizeof qd0);
    memset(x_c, 0, sizeof x_c);
    memset(q_arm, 0, sizeof q_arm);
    memset(u, 0, sizeof u);
    memset(cmd, 0, sizeof cmd);
    if (CTL(plant_momentum)(q, qd0, p) != ARMCTL_OK)
        return 1;
    to_arm(q, q_arm);
    memcpy(q_prev, q_arm, sizeof q_arm);
    memcpy(q_hold, q_arm, sizeof q_arm); /* hold targets: the start-up angles */

    clock_gettime(CLOCK_MONOTONIC, &next);
    for (k = 0; k < periods; k++) {
        const double t = (double)k * Ts;
        double start, stop, late;
        unsigned long sat = 0;
        int status;
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
        start = now_s();
        late = start - ((double)next.tv_sec + 1e-9 * (double)next.tv_nsec);
        if (late > late_max)
            late_max = late;

        to_arm(q, q_arm); /* "read the encoders" */
        if (k == fault_at)
            q_arm[0] = NAN;
        for (r = 0; r < CTL_NRESETS; r++)
            if (k > 0 && k == lround(CTL(resets)[r] * rate))
                for (i = 0; i < CTL_M; i++)
                    x_c[i] = 0.0;
        status = holding ? ARMCTL_OK : CTL(reference)(t, q_d, qd_d, qdd_d);
        if (!holding && status == ARMCTL_OK)
            status = CTL(period)(t, Ts, q_arm, q_prev, q_hold, q_d, qd_d, qdd_d, x_c,
                CTL(gains_default), u, x_next, cmd, &sat);
        if (!holding && status == ARMCTL_OK) {
            memcpy(x_c, x_next, sizeof x_c);
            saturated_periods += sat != 0;
        } else {
            /* a reading that is not finite: the last good one stands in for it */
            const double *reading = all_finite(q_arm, CTL_NQ) ? q_arm : q_prev;
            if (!holding) { /* latch: hold at the angles of this instant */
                refused++;
                holding = 1;
                fprintf(stderr, "period %ld: status %d: holding the arm\n", k, status);
                memcpy(q_hold, reading, sizeof q_hold);
            }
            held++;
            if (CTL(hold)(Ts, reading, q_prev, q_hold, cmd) != ARMCTL_OK)
                memset(cmd, 0, sizeof cmd); /* no current */
        }
        if (all_finite(q_arm, CTL_NQ))
            memcpy(q_prev, q_arm, sizeof q_arm);
        stop = now_s();

        compute_sum += stop - start;
        if (stop - start > compute_max)
            compute_max = stop - start;
        add_ns(&next, (long)(Ts * 1e9 + 0.5));
        if (stop > (double)next.tv_sec + 1e-9 * (double)next.tv_nsec)
            misses++;

        /* "write the command": the plant moves for one period under it */
        if (CTL(plant_input)(cmd, u_plant) != ARMCTL_OK
            || CTL(plant_step)(Ts / (double)substeps, substeps, u_plant, q, p) != ARMCTL_OK) {
            fprintf(stderr, "period %ld: the simulated plant failed\n", k);
            return 1;
        }
    }
    if (CTL(reference)((double)periods * Ts, q_d, qd_d, qdd_d) != ARMCTL_OK)
        return 1;
    for (i = 0; i < CTL_N; i++)
        if (fabs(q[i] - q_d[i]) > err)
            err = fabs(q[i] - q_d[i]);
    printf("periods %ld at %.0f Hz\n", periods, rate);
    printf("compute mean %.2f us, max %.2f us\n", 1e6 * compute_sum / (double)periods,
        1e6 * compute_max);
    printf("wake-up lateness max %.1f us, missed deadlines %ld\n", 1e6 * late_max, misses);
    printf("saturated periods %ld, refused periods %ld, held periods %ld\n", saturated_periods,
        refused, held);
    printf("final |q - q_d| max %.3g rad\n", err);
    for (i = 0; i < CTL_N; i++)
        if (!isfinite(q[i]))
            return 1;
    return refused ? 1 : 0;
}
