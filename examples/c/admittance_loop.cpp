// admittance_loop: the observer in a fixed-rate control loop, in C++.
//
// A one-axis admittance-controlled robot (paper, section 4) is pushed by its operator
// against a stiff wall. The handle's force sensor feeds the admittance m dv_d/dt + c v_d = f
// (eq. 7) and the observer; the velocity controller's gain is K = K* eta (eq. 14). With the
// gain fixed (no-observer), the contact chatters; with eta it stays calm. Every period:
// read the sensor, step the observer (O(1), no allocation), scale the gain, command.
//
//   make admittance_loop && ./admittance_loop [seconds=6] [no-observer] [realtime]
//
// prints time,force,index,eta,gain (CSV, %.17g). `realtime` paces the loop at 1 kHz with
// sleep_until, as a controller thread would; without it the loop runs as fast as it can on a
// simulated clock (the same numbers). The plant is simulated here; on a robot, its three
// lines are the sensor read and the command write.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <thread>
#include <vector>

#include "vibtool_observer.h"

int main(int argc, char **argv) {
    double seconds = 6.0;
    bool observe = true, realtime = false;
    for (int i = 1; i < argc; i++) {
        if (std::strncmp(argv[i], "seconds=", 8) == 0)
            seconds = std::atof(argv[i] + 8);
        else if (std::strcmp(argv[i], "no-observer") == 0)
            observe = false;
        else if (std::strcmp(argv[i], "realtime") == 0)
            realtime = true;
        else {
            std::fprintf(stderr, "Error: arguments are seconds=S, no-observer, realtime\n");
            return 2;
        }
    }
    const double dt = 0.001;                          // a 1 kHz loop
    const double k_star = 4000.0;                     // K*, the velocity loop's gain (N s/m)
    const double m = 5.0, c = 10.0;                   // admittance (kg, N s/m)
    const double mass = 40.0, friction = 20.0;        // the robot (kg, N s/m)
    const double wall = 0.05, wall_stiffness = 2e5;   // the stiff environment (m, N/m)
    const double push = 20.0;                         // the operator's force (N)

    // The observer: sized once, before the loop (here on the heap; a static array works too).
    int64_t h, w;
    if (vib_windows(0.25, 0.03, dt, &h, &w) != VIB_OK) return 1;
    const vib_params params = {0.02, INFINITY, 40.0 * dt, 2.0 * dt, 10.0, 30.0, 0.1, 0.0, 0};
    std::vector<double> memory(vib_size(h, w) / sizeof(double) + 1);
    vib_observer *obs = vib_init(memory.data(), memory.size() * sizeof(double), h, w, &params);
    if (obs == nullptr) return 1;

    std::deque<double> command(2, 0.0);  // the drive's two-period delay
    double x = 0.0, v = 0.0, v_desired = 0.0;
    auto next = std::chrono::steady_clock::now();
    const auto period = std::chrono::microseconds(1000);
    std::printf("time,force,index,eta,gain\n");
    const long steps = std::lround(seconds / dt);
    for (long k = 0; k < steps; k++) {
        const double t = k * dt;
        // sensor: the handle's force, the operator's push less the wall's reaction
        const double contact = x > wall ? wall_stiffness * (x - wall) : 0.0;
        const double force = (t > 0.2 ? push : 0.0) - contact;

        vib_output out;
        if (vib_step(obs, t, force, &out) != VIB_OK) return 1;  // a bad sample: stop safely
        const double eta = observe ? out.eta : 1.0;
        const double gain = k_star * eta;  // eq. 14

        v_desired += dt / m * (force - c * v_desired);  // admittance, eq. 7
        command.push_back(gain * (v_desired - v));
        const double u = command.front();
        command.pop_front();
        // the robot (simulated): mass, friction and the wall
        v += dt * (u - friction * v - contact) / mass;
        x += dt * v;
        std::printf("%.17g,%.17g,%.17g,%.17g,%.17g\n", t, force, out.index, eta, gain);
        if (realtime) {
            next += period;
            std::this_thread::sleep_until(next);
        }
    }
    return 0;
}
