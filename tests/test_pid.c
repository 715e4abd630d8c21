// One PID loop and the mixer.
#include <math.h>

#include "core/mixer.h"
#include "core/pid.h"
#include "harness.h"

static PidGains gains(double kp, double ki, double kd, double lo, double hi) {
    return (PidGains){.kp = kp, .ki = ki, .kd = kd, .out_min = lo, .out_max = hi};
}

static void test_proportional_and_limits(void) {
    Pid pid;
    PidGains g = gains(2.0, 0.0, 0.0, -1.0, 1.0);
    pid_init(&pid, &g);
    ENSURE_NEAR(pid_update(&pid, 0.3, 0.1, 0.0, 0.01), 0.4, 1e-15);
    ENSURE(!pid.last.saturated);
    ENSURE_NEAR(pid_update(&pid, 3.0, 0.0, 0.0, 0.01), 1.0, 0);
    ENSURE(pid.last.saturated);
    ENSURE_NEAR(pid_update(&pid, -3.0, 0.0, 0.0, 0.01), -1.0, 0);
    ENSURE(pid.last.saturated);
}

// the integral accumulates e dt while the output is within its limits
static void test_integral(void) {
    Pid pid;
    PidGains g = gains(0.0, 0.5, 0.0, -10, 10);
    pid_init(&pid, &g);
    for (int k = 0; k < 100; k++) {
        pid_update(&pid, 1.0, 0.0, 0.0, 0.01);
    }
    // the output lags the integral by one update (forward Euler)
    ENSURE_NEAR(pid.last.i, 0.5 * 0.99, 1e-12);
    ENSURE_NEAR(pid.iterm, 0.5 * 1.0, 1e-12);
}

// seed §3.3: frozen while beyond a bound with the error pushing further out, and it comes
// back as soon as the error turns
static void test_anti_windup(void) {
    Pid pid;
    PidGains g = gains(1.0, 2.0, 0.0, -1.0, 1.0);
    pid_init(&pid, &g);
    // a large positive error: the output saturates after a few updates
    int k = 0;
    while (!pid.last.frozen && k < 1000) {
        pid_update(&pid, 0.8, 0.0, 0.0, 0.01);
        k++;
    }
    ENSURE(pid.last.frozen);
    double held = pid.iterm;
    for (int j = 0; j < 1000; j++) {
        pid_update(&pid, 0.8, 0.0, 0.0, 0.01);
        ENSURE(pid.last.frozen);
        ENSURE(pid.last.saturated);
    }
    ENSURE_NEAR(pid.iterm, held, 0); // no windup over 10 s of saturation
    ENSURE(held <= 1.0);
    // the error turns: the integrator runs again at once and the output leaves the bound
    double out = pid_update(&pid, -0.1, 0.0, 0.0, 0.01);
    ENSURE(!pid.last.frozen);
    ENSURE(out < 1.0);
    pid_update(&pid, -0.1, 0.0, 0.0, 0.01);
    ENSURE(pid.iterm < held);

    // below the lower bound with a negative error: frozen the same way
    Pid low;
    pid_init(&low, &g);
    for (int j = 0; j < 500; j++) {
        pid_update(&low, -0.8, 0.0, 0.0, 0.01);
    }
    ENSURE(low.last.frozen);
    ENSURE(low.iterm >= -1.0);
}

// a positive error beyond the lower bound (or negative beyond the upper) is not frozen:
// integrating brings the output back
static void test_anti_windup_only_outward(void) {
    Pid pid;
    PidGains g = gains(0.0, 1.0, -0.0, -1.0, 1.0);
    pid_init(&pid, &g);
    pid.iterm = -5.0; // deep below the lower bound
    pid_update(&pid, 0.5, 0.0, 0.0, 0.01);
    ENSURE(pid.last.saturated);
    ENSURE(!pid.last.frozen);
    ENSURE_NEAR(pid.iterm, -5.0 + 0.5 * 0.01, 1e-15);
}

// derivative on the measurement: a jump of the reference changes only the P term
static void test_no_derivative_kick(void) {
    Pid pid;
    PidGains g = gains(1.0, 0.0, 3.0, -100, 100);
    pid_init(&pid, &g);
    double a = pid_update(&pid, 0.0, 0.2, 0.5, 0.01);
    ENSURE_NEAR(pid.last.d, -1.5, 1e-15);
    double b = pid_update(&pid, 10.0, 0.2, 0.5, 0.01);
    ENSURE_NEAR(pid.last.d, -1.5, 1e-15);
    ENSURE_NEAR(b - a, 10.0, 1e-12);
}

// the derivative filter is a first-order low-pass with time constant tf
static void test_derivative_filter(void) {
    Pid pid;
    PidGains g = gains(0.0, 0.0, 1.0, -100, 100);
    g.tf = 0.1;
    pid_init(&pid, &g);
    pid_update(&pid, 0.0, 0.0, 0.0, 0.001); // primes at 0
    double dt = 0.001, d = 0;
    for (int k = 0; k < 100; k++) { // 0.1 s of a unit rate: -1 * (1 - e^-1)
        d = pid_update(&pid, 0.0, 0.0, 1.0, dt);
    }
    ENSURE_NEAR(d, -(1.0 - exp(-1.0)), 3e-3);
}

// changing ki keeps the integral contribution (no bump); ki = 0 clears it
static void test_bumpless_gain_change(void) {
    Pid pid;
    PidGains g = gains(1.0, 1.0, 0.0, -10, 10);
    pid_init(&pid, &g);
    for (int k = 0; k < 50; k++) {
        pid_update(&pid, 1.0, 0.5, 0.0, 0.01);
    }
    double before = pid_update(&pid, 1.0, 0.5, 0.0, 0.01);
    g.ki = 4.0;
    pid_set_gains(&pid, &g);
    double after = pid_update(&pid, 1.0, 0.5, 0.0, 0.01);
    ENSURE_NEAR(after, before + 1.0 * 0.5 * 0.01, 1e-12);
    g.ki = 0.0;
    pid_set_gains(&pid, &g);
    ENSURE_NEAR(pid_update(&pid, 1.0, 0.5, 0.0, 0.01), 0.5, 1e-15);
}

// mix then unmix gives back what was asked when the rotors can give it
static void test_mixer_round_trip(void) {
    double d = 0.2, tmax = 8.0, t[4];
    static const double cases[][2] = {{19.62, 0.0}, {19.62, 0.8}, {10.0, -1.2}, {28.0, 0.3}};
    for (size_t k = 0; k < 4; k++) {
        ENSURE(!mixer_mix(cases[k][0], cases[k][1], d, tmax, t));
        double tt, tau;
        mixer_unmix(t, d, &tt, &tau);
        ENSURE_NEAR(tt, cases[k][0], 1e-12);
        ENSURE_NEAR(tau, cases[k][1], 1e-12);
        // pairs on one side are equal
        ENSURE_NEAR(t[0], t[1], 0);
        ENSURE_NEAR(t[2], t[3], 0);
    }
}

// saturation: attitude first, every rotor within [0, tmax]
static void test_mixer_saturation(void) {
    double d = 0.2, tmax = 8.0, t[4], tt, tau;
    // too much collective with some torque: the torque survives, the collective is clipped
    ENSURE(mixer_mix(40.0, 1.0, d, tmax, t));
    mixer_unmix(t, d, &tt, &tau);
    ENSURE_NEAR(tau, 1.0, 1e-12);
    ENSURE(tt < 40.0);
    for (int i = 0; i < 4; i++) {
        ENSURE(t[i] >= 0.0 && t[i] <= tmax);
    }
    ENSURE_NEAR(fmax(fmax(t[0], t[1]), fmax(t[2], t[3])), tmax, 1e-12);
    // too little collective for the torque: collective raised to keep it
    ENSURE(mixer_mix(0.5, -1.0, d, tmax, t));
    mixer_unmix(t, d, &tt, &tau);
    ENSURE_NEAR(tau, -1.0, 1e-12);
    ENSURE_NEAR(fmin(fmin(t[0], t[1]), fmin(t[2], t[3])), 0.0, 1e-12);
    // more torque than any collective allows: limited to d * 2 * tmax
    ENSURE(mixer_mix(16.0, 100.0, d, tmax, t));
    mixer_unmix(t, d, &tt, &tau);
    ENSURE_NEAR(tau, d * 2 * tmax, 1e-12);
    ENSURE_NEAR(tt, 16.0, 1e-12);
}

static const TestCase cases[] = {
    {"proportional_and_limits", test_proportional_and_limits},
    {"integral", test_integral},
    {"anti_windup", test_anti_windup},
    {"anti_windup_only_outward", test_anti_windup_only_outward},
    {"no_derivative_kick", test_no_derivative_kick},
    {"derivative_filter", test_derivative_filter},
    {"bumpless_gain_change", test_bumpless_gain_change},
    {"mixer_round_trip", test_mixer_round_trip},
    {"mixer_saturation", test_mixer_saturation},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
