/* Runs a fuzz harness over files and directories of inputs (the seed corpus
 * in CTest, or a crash to reproduce), with any compiler: no libFuzzer. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <selfmotion/json.h>

#include "fuzz.h"

static int run_file(const char *path)
{
    char msg[512];
    size_t n;
    char *buf = sm_json_read_file(path, &n, msg, sizeof msg);
    if (!buf)
        return fprintf(stderr, "%s\n", msg), 0;
    /* exactly n bytes, as libFuzzer hands them, so that ASan sees any read
     * past the input's end */
    uint8_t *input = malloc(n ? n : 1);
    if (!input)
        return free(buf), fprintf(stderr, "%s: out of memory\n", path), 0;
    memcpy(input, buf, n);
    free(buf);
    LLVMFuzzerTestOneInput(input, n);
    free(input);
    return 1;
}

int main(int argc, char **argv)
{
    long inputs = 0;
    for (int i = 1; i < argc; i++) {
        struct stat st;
        if (stat(argv[i], &st) != 0)
            return perror(argv[i]), 2;
        if (!S_ISDIR(st.st_mode)) {
            inputs += run_file(argv[i]);
            continue;
        }
        DIR *d = opendir(argv[i]);
        for (struct dirent *e; d && (e = readdir(d));) {
            char path[4096];
            if (e->d_name[0] == '.')
                continue;
            snprintf(path, sizeof path, "%s/%s", argv[i], e->d_name);
            inputs += run_file(path);
        }
        if (d)
            closedir(d);
    }
    printf("%ld inputs, no crash\n", inputs);
    return inputs > 0 ? 0 : 2;
}
