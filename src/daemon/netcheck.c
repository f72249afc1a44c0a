/* See netcheck.h.  /proc/net/route prints each destination and mask as the
 * 32-bit word the kernel holds, in network byte order, read as a host
 * integer: comparing it with the group's four bytes copied into a word of
 * the same host order needs no byte swapping on any host. */
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "netcheck.h"

#define RTF_UP 0x1

int sm_net_udpm_group(const char *url, unsigned char group[4])
{
    unsigned a[4];
    char end;
    if (strncmp(url, "udpm://", 7) != 0 || sscanf(url + 7, "%u.%u.%u.%u%c", &a[0], &a[1], &a[2], &a[3], &end) < 4)
        return 0;
    for (int i = 0; i < 4; i++) {
        if (a[i] > 255)
            return 0;
        group[i] = (unsigned char)a[i];
    }
    return 1;
}

long sm_net_recv_buf_size(const char *url)
{
    const char *q = strchr(url, '?');
    for (const char *p = q ? q + 1 : NULL; p && *p; p = strchr(p, '&') ? strchr(p, '&') + 1 : NULL)
        if (strncmp(p, "recv_buf_size=", 14) == 0)
            return strtol(p + 14, NULL, 10);
    return 0;
}

int sm_net_route_covers(const char *route_table, const unsigned char group[4])
{
    uint32_t addr;
    memcpy(&addr, group, 4);
    const char *line = strchr(route_table, '\n'); /* past the header */
    while (line && *++line) {
        char iface[64];
        unsigned dest, gateway, flags, refcnt, use, metric, mask;
        if (sscanf(line, "%63s %x %x %x %u %u %u %x", iface, &dest, &gateway, &flags, &refcnt, &use, &metric,
                   &mask) == 8 &&
            (flags & RTF_UP) && (addr & mask) == dest)
            return 1;
        line = strchr(line, '\n');
    }
    return 0;
}

void sm_net_explain_open_failure(const char *url, const char *route_table, char *msg, size_t len)
{
    unsigned char g[4];
    if (strncmp(url, "udpm://", 7) == 0 && !sm_net_udpm_group(url, g))
        snprintf(msg, len, "the URL is not udpm://GROUP:PORT?options with a dotted IPv4 group "
                           "(LCM's default is udpm://239.255.76.67:7667?ttl=0)");
    else if (strncmp(url, "udpm://", 7) != 0)
        snprintf(msg, len, "check the provider and its address (udpm://GROUP:PORT?ttl=0, "
                           "tcpq://HOST:PORT, file:///PATH?mode=r|w, memq://); LCM's own message above "
                           "says which part it refused");
    else if (route_table && !sm_net_route_covers(route_table, g))
        snprintf(msg, len, "this host has no route for the multicast group %u.%u.%u.%u (no default route, "
                           "none for 224.0.0.0/4), so LCM cannot send to it; for this host alone add one "
                           "through the loopback: sudo ip route add 224.0.0.0/4 dev lo (and sudo ip link "
                           "set lo multicast on); for a fleet on several hosts use the interface that "
                           "reaches them instead of lo; macOS: sudo route add -net 224.0.0.0/4 -interface "
                           "lo0",
                 g[0], g[1], g[2], g[3]);
    else
        snprintf(msg, len, "LCM's own message above says which call failed; the usual causes: an "
                           "interface without multicast (ip link set DEV multicast on), a firewall "
                           "dropping the group's packets, or a group outside 224.0.0.0/4; where "
                           "multicast is not allowed at all, run lcm-tcpq-server and use tcpq://HOST:PORT");
}

int sm_net_recv_buf_warning(const char *url, long rmem_max, char *msg, size_t len)
{
    long asked = sm_net_recv_buf_size(url);
    if (asked <= 0 || rmem_max <= 0 || asked <= rmem_max)
        return 0;
    snprintf(msg, len, "%s asks for a receive buffer of %ld bytes, but net.core.rmem_max caps it at %ld: "
                       "a burst of requests or large replies beyond that is dropped by the kernel; raise "
                       "the cap: sudo sysctl -w net.core.rmem_max=%ld (and in /etc/sysctl.d/ to keep it)",
             url, asked, rmem_max, asked);
    return 1;
}

int sm_net_read_text(const char *path, char *buf, size_t len)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    size_t n = fread(buf, 1, len - 1, f);
    buf[n] = '\0';
    fclose(f);
    return 1;
}
