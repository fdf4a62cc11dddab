/* A controller of the testbed in C, over the bridge's UDP protocol (docs/bridge.md, version 1):
 *
 *     cc -O2 -ffp-contract=off -o remote_pd examples/remote_pd.c
 *     ./remote_pd 9000 &
 *     python -m atmd_mujoco.run --quake elcentro \
 *         --controller 'remote:udp://127.0.0.1:9000?sensors=roof_displacement,roof_velocity'
 *
 * (the first two sensors named must be those two; more may follow, unread). The law is examples/roof_pd.py's
 * PD on the roof, u = u_max clip(KD x_roof + KV v_roof, -1, 1), so the run gives the numbers of `--controller policy:examples/roof_pd.py:make` (-ffp-contract=off: no fused multiply-add, the
 * same rounding as Python's). Every field is a little-endian float64; the client listens on 127.0.0.1:PORT (port 0:
 * any, printed), answers one testbed's HELLO, then one FORCE per SENSOR packet, until the testbed's BYE.
 * Usage: remote_pd PORT [SESSIONS (default 1; 0: forever)] [BIND_ADDRESS (default 127.0.0.1)]
 */
#include <arpa/inet.h>
#include <math.h>
#include <netinet/in.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#define VERSION 1
#define HELLO (-1.0)
#define BYE (-2.0)
#define HEADER_FIELDS 12
#define MAX_SENSORS 1024
static const double KD = 20.0; /* u / u_max per m of roof displacement */
static const double KV = 1.0;  /* u / u_max per m/s of roof velocity */

/* Little-endian float64 <-> double, whatever the host's byte order. */
static double get_f64(const unsigned char *p) {
    uint64_t bits = 0;
    for (int i = 7; i >= 0; i--) bits = (bits << 8) | p[i];
    double x;
    memcpy(&x, &bits, 8);
    return x;
}

static void put_f64(unsigned char *p, double x) {
    uint64_t bits;
    memcpy(&bits, &x, 8);
    for (int i = 0; i < 8; i++) { p[i] = (unsigned char)(bits & 0xff); bits >>= 8; }
}

static void reply(int fd, const struct sockaddr_in *to, double seq, double value) {
    unsigned char out[16];
    put_f64(out, seq);
    put_f64(out + 8, value);
    sendto(fd, out, sizeof out, 0, (const struct sockaddr *)to, sizeof *to);
}

int main(int argc, char **argv) {
    if (argc < 2) { fprintf(stderr, "usage: %s PORT [SESSIONS] [BIND_ADDRESS]\n", argv[0]); return 2; }
    int sessions = argc > 2 ? atoi(argv[2]) : 1;
    const char *bind_address = argc > 3 ? argv[3] : "127.0.0.1";
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    struct sockaddr_in me = {0};
    me.sin_family = AF_INET;
    me.sin_port = htons((uint16_t)atoi(argv[1]));
    if (inet_pton(AF_INET, bind_address, &me.sin_addr) != 1 || bind(fd, (struct sockaddr *)&me, sizeof me) != 0) {
        fprintf(stderr, "error: cannot listen on udp %s:%s\n", bind_address, argv[1]);
        return 2;
    }
    socklen_t len = sizeof me;
    getsockname(fd, (struct sockaddr *)&me, &len);
    printf("serving the roof PD law on udp://%s:%d (protocol %d)\n", bind_address, ntohs(me.sin_port), VERSION);
    fflush(stdout);

    static unsigned char buf[65536];
    struct sockaddr_in peer = {0}, from;
    int in_session = 0, served = 0;
    long n = 0;
    double u_max = 0.0;
    while (sessions <= 0 || served < sessions) {
        socklen_t flen = sizeof from;
        ssize_t got = recvfrom(fd, buf, sizeof buf, 0, (struct sockaddr *)&from, &flen);
        if (got < 8) continue;
        double seq = get_f64(buf);
        int same = in_session && from.sin_addr.s_addr == peer.sin_addr.s_addr && from.sin_port == peer.sin_port;
        if (seq == HELLO && got >= 8 * HEADER_FIELDS) {
            if (in_session && !same) { reply(fd, &from, HELLO, 4.0); continue; } /* busy */
            double version = get_f64(buf + 8), count = get_f64(buf + 16);
            /* the first two sensors must be the roof's displacement and velocity (?sensors=roof_displacement,
             * roof_velocity,...): the text is the building's name, then one sensor name per line */
            const char *text = (const char *)buf + 8 * HEADER_FIELDS, *end = (const char *)buf + got;
            const char *first = memchr(text, '\n', (size_t)(end - text));
            const char *second = first ? memchr(first + 1, '\n', (size_t)(end - first - 1)) : NULL;
            int ok_names = count >= 2.0 && count <= MAX_SENSORS && second && end - second > 4 &&
                           strncmp(first + 1, "disp_", 5) == 0 && strncmp(second + 1, "vel_", 4) == 0;
            double status = version != VERSION ? 1.0 : (ok_names ? 0.0 : 2.0);
            reply(fd, &from, HELLO, status);
            if (status == 0.0) {
                n = (long)count;
                u_max = get_f64(buf + 32);
                peer = from;
                in_session = 1;
                fprintf(stderr, "serving a testbed: every %g ms, force limit %g N\n", 1e3 * get_f64(buf + 24), u_max);
            }
            continue;
        }
        if (!same) continue;                         /* only the testbed that made the handshake */
        if (seq == BYE) { in_session = 0; served++; continue; }
        if (got != 8 * (n + 2) || n > MAX_SENSORS) continue;
        double x = get_f64(buf + 16), v = get_f64(buf + 24);
        double a = KD * x + KV * v;
        a = a > 1.0 ? 1.0 : (a < -1.0 ? -1.0 : a);
        reply(fd, &peer, seq, a * u_max);
    }
    close(fd);
    return 0;
}
