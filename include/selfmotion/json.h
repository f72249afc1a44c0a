/* JSON front end of selfmotion: requests in, results out (cJSON). */
#ifndef SM_JSON_H
#define SM_JSON_H

#include <selfmotion/selfmotion.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SM_NAME_LEN 128

/* A parsed request with the storage its pointers refer to. */
typedef struct {
    sm_request req;
    sm_obstacle *obstacles; /* malloc'd; sm_json_request_free */
    sm_obstacle3 *obstacles3; /* a seven-joint arm's, likewise */
    char name[SM_NAME_LEN];
} sm_json_request;

/* Parses text into out (sm_request_init defaults for absent keys).  Unknown
 * keys, wrong types and wrong lengths are errors; the message names the
 * key ("obstacles[1].vertices[2]: ...").  Returns SM_OK or SM_INVALID. */
sm_status sm_json_read_request(const char *text, sm_json_request *out, char *msg, size_t len);
void sm_json_request_free(sm_json_request *r);

/* The whole of a file ("-": standard input), NUL-terminated, malloc'd;
 * *size (when not NULL) gets its length.  NULL, with why in msg, when it
 * cannot be read or out of memory: never a part of it. */
char *sm_json_read_file(const char *path, size_t *size, char *msg, size_t len);

/* The result as JSON text (malloc'd, caller frees); NULL when out of memory.
 * Non-finite numbers (undefined joint rates) are written as null. */
char *sm_json_write_result(const sm_result *res, const char *name, int compact);

#ifdef __cplusplus
}
#endif

#endif /* SM_JSON_H */
