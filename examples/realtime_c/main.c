/* The generated controller period at a fixed rate against the generated plant.
 *
 *   ./realtime [seconds=3] [rate=1000]
 *
 * Per period k (scheduled start t0 + k Ts, CLOCK_MONOTONIC, clock_nanosleep to it):
 * measure the plant's angles (placed on the arm's joints as the encoders would give
 * them), sample the reference, run CTL(period) (law, x_c Euler step, commands through
 * the actuation chain, finiteness checks, saturation), reset x_c at the phase switches,
 * then let the plant move for one period under the held command (CTL(plant_step)).
 * A real arm replaces the plant with its drivers: read encoders, CTL(period), write.
 *
 * Prints the periods, the period's compute time (mean / max, microseconds), the wake-up
 * lateness and missed deadlines, and the final tracking error; exits 1 if the controller
 * ever refused its inputs or outputs (non-finite).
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
    const double Ts = 1.0 / rate;
    const long periods = (long)(seconds * rate + 0.5);
    const long substeps = CTL_SUBSTEPS;
    double q[CTL_N], p[CTL_N], qd0[CTL_N], u[CTL_N], u_plant[CTL_N];
    double q_d[CTL_N], qd_d[CTL_N], qdd_d[CTL_N];
    double q_arm[CTL_NQ], q_prev[CTL_NQ], q_hold[CTL_NQ], cmd[CTL_NCMD];
    double x_c[CTL_M + 1], x_next[CTL_M + 1];
    double compute_sum = 0.0, compute_max = 0.0, late_max = 0.0, err = 0.0;
    long k, misses = 0, refused = 0, saturated_periods = 0;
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
    CTL(plant_momentum)(q, qd0, p);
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
        for (r = 0; r < CTL_NRESETS; r++)
            if (k > 0 && k == lround(CTL(resets)[r] * rate))
                for (i = 0; i < CTL_M; i++)
                    x_c[i] = 0.0;
        CTL(reference)(t, q_d, qd_d, qdd_d);
        status = CTL(period)(t, Ts, q_arm, q_prev, q_hold, q_d, qd_d, qdd_d, x_c,
            CTL(gains_default), u, x_next, cmd, &sat);
        if (status == ARMCTL_OK) {
            memcpy(x_c, x_next, sizeof x_c);
            saturated_periods += sat != 0;
        } else {
            refused++; /* a real loop switches to its hold law here; keep the last command */
        }
        memcpy(q_prev, q_arm, sizeof q_arm);
        stop = now_s();

        compute_sum += stop - start;
        if (stop - start > compute_max)
            compute_max = stop - start;
        add_ns(&next, (long)(Ts * 1e9 + 0.5));
        if (stop > (double)next.tv_sec + 1e-9 * (double)next.tv_nsec)
            misses++;

        /* "write the command": the plant moves for one period under it */
        CTL(plant_input)(cmd, u_plant);
        CTL(plant_step)(Ts / (double)substeps, substeps, u_plant, q, p);
    }
    CTL(reference)((double)periods * Ts, q_d, qd_d, qdd_d);
    for (i = 0; i < CTL_N; i++)
        if (fabs(q[i] - q_d[i]) > err)
            err = fabs(q[i] - q_d[i]);
    printf("periods %ld at %.0f Hz\n", periods, rate);
    printf("compute mean %.2f us, max %.2f us\n", 1e6 * compute_sum / (double)periods,
        1e6 * compute_max);
    printf("wake-up lateness max %.1f us, missed deadlines %ld\n", 1e6 * late_max, misses);
    printf("saturated periods %ld, refused periods %ld\n", saturated_periods, refused);
    printf("final |q - q_d| max %.3g rad\n", err);
    for (i = 0; i < CTL_N; i++)
        if (!isfinite(q[i]))
            return 1;
    return refused ? 1 : 0;
}
