/* What the daemon checks of the host's network before and after opening
 * LCM, so that the failures LCM users meet most (no multicast route, a
 * receive buffer the kernel caps) come with their cause and fix.  Pure
 * functions of the texts given; the daemon reads /proc. */
#ifndef SM_DAEMON_NETCHECK_H
#define SM_DAEMON_NETCHECK_H

#include <stddef.h>

/* The udpm URL's group as its four bytes; 0 when url is not udpm:// with a
 * dotted IPv4 group. */
int sm_net_udpm_group(const char *url, unsigned char group[4]);

/* The URL's recv_buf_size option in bytes; 0 when it has none. */
long sm_net_recv_buf_size(const char *url);

/* Whether a route in route_table (the text of /proc/net/route) that is up
 * covers group: one for 224.0.0.0/4, a default route, or any other. */
int sm_net_route_covers(const char *route_table, const unsigned char group[4]);

/* Why lcm_create(url) most likely failed and what fixes it, into msg.
 * route_table is /proc/net/route's text, or NULL where there is none (not
 * Linux). */
void sm_net_explain_open_failure(const char *url, const char *route_table, char *msg, size_t len);

/* A warning and its fix, into msg, when the URL asks for a receive buffer
 * larger than rmem_max (net.core.rmem_max) lets the kernel give; 0 when
 * there is nothing to say. */
int sm_net_recv_buf_warning(const char *url, long rmem_max, char *msg, size_t len);

/* The first len - 1 bytes of a file as text; 0 when it cannot be read. */
int sm_net_read_text(const char *path, char *buf, size_t len);

#endif
