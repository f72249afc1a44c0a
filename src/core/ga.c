/* The paper's real-coded GA with hypermutation, over one gene (a6) or a few
 * (the repair's redundancy at the two ends with a6).
 *
 * Each generation keeps the best selection_rate share of the population,
 * refills the rest with blend-crossover children of rank-weighted parents,
 * then mutates mutation_rate of everyone but the best (so the best never
 * gets worse).  A mutation is a step of random size on a log scale, from the
 * whole range down to 2^-MAX_STEP_EXP of it, so the search can both jump
 * and settle onto a feasibility boundary.  Hypermutation: after
 * STALL_GENERATIONS without improvement the mutants are redrawn over the
 * whole range instead, to find feasible intervals not yet seen. */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "deadline.h"
#include "ga.h"
#include "rng.h"

#define MAX_STEP_EXP 30
#define STALL_GENERATIONS 10

int sm_cost_better(const sm_cost *a, const sm_cost *b)
{
    if (a->violations != b->violations)
        return a->violations < b->violations;
    return a->objective < b->objective;
}

typedef struct {
    double x[SM_GA_MAX_GENES];
    sm_cost cost;
    int stale; /* changed since its cost was computed */
} individual;

static int uniform_index(sm_rng *rng, int n)
{
    int i = (int)(sm_rng_uniform(rng) * n);
    return i < n ? i : n - 1;
}

/* Rank weighting: parent k of keep is chosen with weight keep - k. */
static int pick_parent(sm_rng *rng, int keep)
{
    double total = 0.5 * keep * (keep + 1), u = sm_rng_uniform(rng) * total, acc = 0.0;
    for (int k = 0; k < keep; k++) {
        acc += keep - k;
        if (u < acc)
            return k;
    }
    return keep - 1;
}

/* Insertion sort: stable, so ties keep their order and runs repeat exactly. */
static void sort_population(individual *pop, int n)
{
    for (int i = 1; i < n; i++) {
        individual v = pop[i];
        int j = i - 1;
        while (j >= 0 && sm_cost_better(&v.cost, &pop[j].cost)) {
            pop[j + 1] = pop[j];
            j--;
        }
        pop[j + 1] = v;
    }
}

/* The keep best costs seen so far, in a max-heap, so that its top is the
 * cost an individual must beat to survive the next selection. */
typedef struct {
    sm_cost *heap;
    int count, keep;
} survivors;

static void sift_down(survivors *s, sm_cost v)
{
    int i = 0;
    for (;;) {
        int c = 2 * i + 1;
        if (c >= s->count)
            break;
        if (c + 1 < s->count && sm_cost_better(&s->heap[c], &s->heap[c + 1]))
            c++;
        if (!sm_cost_better(&v, &s->heap[c]))
            break;
        s->heap[i] = s->heap[c];
        i = c;
    }
    s->heap[i] = v;
}

static void survivors_add(survivors *s, sm_cost v)
{
    if (s->count == s->keep) {
        if (sm_cost_better(&v, &s->heap[0]))
            sift_down(s, v);
        return;
    }
    int i = s->count++;
    while (i > 0 && sm_cost_better(&s->heap[(i - 1) / 2], &v)) { /* sift up */
        s->heap[i] = s->heap[(i - 1) / 2];
        i = (i - 1) / 2;
    }
    s->heap[i] = v;
}

int sm_give_up_after(const sm_cost *bar, double objective)
{
    if (!bar || !isfinite(objective) || !isfinite(bar->objective))
        return INT_MAX; /* the order needs comparable costs: count in full */
    /* With a worse objective only fewer flagged samples than the bar's would
     * survive; -1: none can, so the count need not be computed at all. */
    return objective > bar->objective ? bar->violations - 1 : bar->violations;
}

/* The costs already computed in this run, by the genes' bits: a converged
 * population breeds copies of its members (blending two equal parents
 * gives them back exactly), and a copy's cost is its original's.  A count
 * cut short (partial) still rules a copy out against a bar it exceeds. */
#define MEMO_SLOTS 4096 /* a power of two, above the paper's budget of 2000 */
#define MEMO_PROBES 8

typedef struct {
    double x[SM_GA_MAX_GENES];
    sm_cost cost;
    int used, partial;
} memo_entry;

static unsigned memo_slot(const double *x)
{
    uint64_t h = 0xcbf29ce484222325ull, bits[SM_GA_MAX_GENES];
    memcpy(bits, x, sizeof bits); /* unused genes are 0 */
    for (int g = 0; g < SM_GA_MAX_GENES; g++)
        h = (h ^ bits[g]) * 0x100000001b3ull;
    return (unsigned)(h ^ (h >> 29)) & (MEMO_SLOTS - 1);
}

static memo_entry *memo_find(memo_entry *memo, const double *x, int *free_slot)
{
    unsigned at = memo_slot(x);
    *free_slot = (int)at; /* no room: the first probe is overwritten */
    for (int k = 0; k < MEMO_PROBES; k++) {
        memo_entry *e = &memo[(at + k) & (MEMO_SLOTS - 1)];
        if (!e->used) {
            *free_slot = (int)((at + k) & (MEMO_SLOTS - 1));
            return NULL;
        }
        if (memcmp(e->x, x, sizeof e->x) == 0)
            return e;
    }
    return NULL;
}

/* The cost of x against bar: from the memo when that settles it, else from
 * cost(), remembered. */
static void cost_of(const double *x, const sm_cost *bar, memo_entry *memo, sm_cost_fn cost, void *ctx,
                    sm_cost *out)
{
    int slot;
    memo_entry *e = memo_find(memo, x, &slot);
    if (e && (!e->partial || e->cost.violations > sm_give_up_after(bar, e->cost.objective))) {
        *out = e->cost;
        return;
    }
    cost(ctx, x, bar, out);
    e = e ? e : &memo[slot];
    memcpy(e->x, x, sizeof e->x);
    e->cost = *out;
    e->used = 1;
    e->partial = out->violations > sm_give_up_after(bar, out->objective);
}

/* An individual strictly worse than keep others cannot survive the next
 * selection, and survivors are all the GA reads again, so its evaluation may
 * stop as soon as that is certain (sm_give_up_after): the survivors, their
 * order and so the whole run are what full evaluations would give.  Only
 * in the last generation does every individual's count have to say whether
 * it is feasible, for the refinement reads the finalists: there the bar
 * counts flagged samples only. */
static long evaluate_stale(individual *pop, int n, int keep, int last, sm_cost *scratch, memo_entry *memo,
                           sm_cost_fn cost, void *ctx, sm_deadline *deadline)
{
    survivors s = {scratch, 0, keep};
    long count = 0;
    for (int i = 0; i < n; i++)
        if (!pop[i].stale)
            survivors_add(&s, pop[i].cost);
    for (int i = 0; i < n; i++)
        if (pop[i].stale && sm_deadline_passed(deadline)) {
            pop[i].cost = (sm_cost){INT_MAX, INFINITY};
            pop[i].stale = 0;
        } else if (pop[i].stale) {
            sm_cost bar = s.heap[0];
            if (last)
                bar.objective = INFINITY;
            cost_of(pop[i].x, s.count == keep ? &bar : NULL, memo, cost, ctx, &pop[i].cost);
            pop[i].stale = 0;
            survivors_add(&s, pop[i].cost);
            count++;
        }
    return count;
}

/* One blend factor per pair: the children lie on the line between the
 * parents, whatever the number of genes. */
static void crossover(individual *pop, int n, int keep, int genes, sm_rng *rng)
{
    for (int j = keep; j < n; j += 2) {
        const double *ma = pop[pick_parent(rng, keep)].x, *pa = pop[pick_parent(rng, keep)].x;
        double beta = sm_rng_uniform(rng);
        for (int g = 0; g < genes; g++) {
            double m = ma[g], f = pa[g];
            pop[j].x[g] = m - beta * (m - f);
            if (j + 1 < n)
                pop[j + 1].x[g] = f + beta * (m - f);
        }
        pop[j].stale = 1;
        if (j + 1 < n)
            pop[j + 1].stale = 1;
    }
}

static void mutate(individual *pop, int n, const sm_ga_params *p, const sm_ga_space *sp,
                   int hyper, sm_rng *rng)
{
    long count = lround(p->mutation_rate * (n - 1));
    for (long m = 0; m < count; m++) {
        individual *v = &pop[1 + uniform_index(rng, n - 1)];
        for (int g = 0; g < sp->genes; g++) {
            double lo = sp->lo[g], hi = sp->hi[g], span = hi - lo;
            if (hyper) {
                v->x[g] = lo + span * sm_rng_uniform(rng);
            } else {
                double step = ldexp(span, -uniform_index(rng, MAX_STEP_EXP + 1));
                v->x[g] = fmin(hi, fmax(lo, v->x[g] + step * (2.0 * sm_rng_uniform(rng) - 1.0)));
            }
        }
        v->stale = 1;
    }
}

static void report(sm_progress_fn progress, void *ctx, int gen, const sm_ga_params *p,
                   const individual *best, long evaluations)
{
    if (!progress)
        return;
    sm_progress pr = {gen, p->generations, best->cost.objective, best->cost.violations, evaluations};
    progress(ctx, &pr);
}

sm_status sm_ga_minimize(const sm_ga_params *p, const sm_ga_space *sp, sm_cost_fn cost, void *ctx,
                         sm_deadline *deadline, sm_progress_fn progress, void *progress_ctx, sm_ga_outcome *out)
{
    int n = p->population;
    int keep = (int)lround(n * p->selection_rate);
    keep = keep < 1 ? 1 : keep > n ? n : keep;
    individual *pop = calloc((size_t)n, sizeof *pop); /* unused genes stay 0 */
    sm_cost *scratch = malloc(sizeof *scratch * (size_t)n);
    memo_entry *memo = calloc(MEMO_SLOTS, sizeof *memo);
    if (!pop || !scratch || !memo) {
        free(pop);
        free(scratch);
        free(memo);
        return SM_INTERNAL;
    }

    sm_rng rng;
    sm_rng_seed(&rng, p->seed);
    for (int i = 0; i < n; i++) {
        for (int g = 0; g < sp->genes; g++)
            pop[i].x[g] = sp->lo[g] + (sp->hi[g] - sp->lo[g]) * sm_rng_uniform(&rng);
        pop[i].stale = 1;
    }
    out->evaluations = evaluate_stale(pop, n, keep, p->generations == 1, scratch, memo, cost, ctx, deadline);
    sort_population(pop, n);
    report(progress, progress_ctx, 1, p, &pop[0], out->evaluations);

    int stall = 0;
    for (int gen = 1; gen < p->generations && !sm_deadline_passed(deadline); gen++) {
        sm_cost before = pop[0].cost;
        int hyper = stall >= STALL_GENERATIONS;
        crossover(pop, n, keep, sp->genes, &rng);
        if (n > 1)
            mutate(pop, n, p, sp, hyper, &rng);
        out->evaluations +=
            evaluate_stale(pop, n, keep, gen == p->generations - 1, scratch, memo, cost, ctx, deadline);
        sort_population(pop, n);
        stall = (hyper || sm_cost_better(&pop[0].cost, &before)) ? 0 : stall + 1;
        report(progress, progress_ctx, gen + 1, p, &pop[0], out->evaluations);
    }
    memcpy(out->best_x, pop[0].x, sizeof out->best_x);
    out->best = pop[0].cost;
    out->finalists = n < SM_GA_FINALISTS ? n : SM_GA_FINALISTS;
    for (int i = 0; i < out->finalists; i++) {
        memcpy(out->finalist_x[i], pop[i].x, sizeof out->finalist_x[i]);
        out->finalist_violations[i] = pop[i].cost.violations;
    }
    free(pop);
    free(scratch);
    free(memo);
    return SM_OK;
}
