/* What the LCM glue files share: reading untrusted bytes before the
 * generated decoders see them, and measuring where the counts sit. */
#ifndef SM_LCM_WIRE_H
#define SM_LCM_WIRE_H

#include <stdint.h>
#include <stdlib.h>

/* ---- untrusted bytes ----
 * The generated decoders allocate count x element bytes before they check
 * that the message holds that many elements, and write through the pointer
 * even when that allocation failed: a packet announcing 2^31 points crashes
 * them.  So the counts are read off the wire first, and a count that is
 * negative or cannot fit in the bytes left is refused as undecodable. */

typedef struct {
    const unsigned char *p;
    int size, pos;
} wire;

static inline int wire_skip(wire *w, int64_t n)
{
    if (n < 0 || w->size - w->pos < n)
        return 0;
    w->pos += (int)n;
    return 1;
}

static inline int wire_int32(wire *w, int32_t *v)
{
    if (w->size - w->pos < 4)
        return 0;
    const unsigned char *b = w->p + w->pos;
    *v = (int32_t)((uint32_t)b[0] << 24 | (uint32_t)b[1] << 16 | (uint32_t)b[2] << 8 | b[3]);
    w->pos += 4;
    return 1;
}

static inline int wire_int64(wire *w, int64_t *v)
{
    int32_t hi, lo;
    if (!wire_int32(w, &hi) || !wire_int32(w, &lo))
        return 0;
    *v = (int64_t)((uint64_t)(uint32_t)hi << 32 | (uint32_t)lo);
    return 1;
}

/* A count of elements that take at least element_size bytes each. */
static inline int wire_count(wire *w, int element_size, int32_t *n)
{
    return wire_int32(w, n) && *n >= 0 && *n <= (w->size - w->pos) / element_size;
}

typedef struct {
    int head;    /* bytes before the count: fixed fields */
    int element; /* bytes per element (1 for the name) */
} stretch;

/* The first byte at which a and b differ, of n. */
static inline int first_difference(const unsigned char *a, const unsigned char *b, int n)
{
    int i = 0;
    while (i < n && a[i] == b[i])
        i++;
    return i;
}

typedef struct {
    unsigned char bytes[512];
    int size;
} probe;

/* m of the generated type encoded into a probe; abort()s when the types
 * grew beyond its room (make it larger). */
#define ENCODE_PROBE(type, m, out)                                                                         \
    do {                                                                                                   \
        (out)->size = type##_encoded_size(m);                                                              \
        if ((out)->size > (int)sizeof (out)->bytes || type##_encode((out)->bytes, 0, (out)->size, m) < 0)  \
            abort();                                                                                       \
    } while (0)

/* The offset of the count in which b differs from a (a: 0, b: 1). */
static inline int count_at(const probe *a, const probe *b)
{
    return first_difference(a->bytes, b->bytes, a->size < b->size ? a->size : b->size) - 3;
}

/* A stretch: its head, then a count of elements that fit in what is left
 * (each takes at least s->element bytes), and with skip_elements their
 * bytes (an obstacle's own vary: the caller walks them). */
static inline int wire_stretch(wire *w, const stretch *s, int skip_elements, int32_t *n)
{
    return wire_skip(w, s->head) && wire_count(w, s->element, n) &&
           (!skip_elements || wire_skip(w, (int64_t)s->element * *n));
}

/* A string's stretch: its length counts the NUL, which must be there. */
static inline int wire_string(wire *w, const stretch *s)
{
    int32_t n;
    return wire_stretch(w, s, 1, &n) && n >= 1 && w->p[w->pos - 1] == 0;
}

/* A message laid out as a string, count - 1 arrays of fixed-size
 * elements, and a fixed tail: a request and a reply both. */
static inline int stretches_fit(const void *buf, int size, const stretch *s, int count, int tail)
{
    wire w = {buf, size, 0};
    int32_t n;
    if (!wire_string(&w, &s[0]))
        return 0;
    for (int k = 1; k < count; k++)
        if (!wire_stretch(&w, &s[k], 1, &n))
            return 0;
    return wire_skip(&w, tail);
}

/* FNV-1a over the message with its utime (bytes 8..15, after the
 * fingerprint) taken as zero: a retry carries a new utime. */
static inline uint64_t content_digest(const unsigned char *buf, int size)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (int i = 0; i < size; i++) {
        h ^= (i >= 8 && i < 16) ? 0u : buf[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

/* Zero means the default wherever zero is not meaningful itself (see
 * path_request_t.lcm). */
static inline double or_default(double v, double dflt) { return v == 0.0 ? dflt : v; }

/* The element and vertex stretches of a set of variable elements (an
 * obstacle set, a reply's samples): none is the set without elements, one
 * with one element, one_inner with one element holding one inner element,
 * all encoded. */
typedef struct {
    stretch outer;  /* the set's head, its count and the element's least size */
    stretch inner;  /* an element's head to its count, and the inner element's size */
    int inner_tail; /* an element's bytes after its inner elements */
} nested;

static inline nested nested_measure(const probe *none, const probe *one, const probe *one_inner, int outer_head_from)
{
    int outer_at = count_at(none, one), inner_at = count_at(one, one_inner);
    nested n;
    n.outer = (stretch){outer_at - outer_head_from, one->size - none->size};
    n.inner = (stretch){inner_at - (outer_at + 4), one_inner->size - one->size};
    /* what follows the element in one is its tail, then what follows the
     * set's count in none */
    n.inner_tail = one->size - (inner_at + 4) - (none->size - (outer_at + 4));
    return n;
}

/* The set's stretch, each element's own walked. */
static inline int wire_nested(wire *w, const nested *s)
{
    int32_t n, k;
    if (!wire_stretch(w, &s->outer, 0, &n))
        return 0;
    for (int32_t i = 0; i < n; i++)
        if (!wire_stretch(w, &s->inner, 1, &k) || !wire_skip(w, s->inner_tail))
            return 0;
    return 1;
}

#endif /* SM_LCM_WIRE_H */
