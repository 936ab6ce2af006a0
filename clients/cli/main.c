/*
 * main.c: `landopt`, the command-line tool. Dispatches to one subcommand per cmd_*.c; the table
 * below is the only list of them and also drives `landopt --help`.
 */
#include "cli.h"
#include "lo_error.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>


static const lo_cli_command commands[] = {
    {"model", "inspect the skier model: `model describe`, `model eval STATE.json`", lo_cmd_model},
    {"study", "the paper's study, solved here: baseline vs ACL-minimising landing, figures",
     lo_cmd_study},
    {"solve", "solve a job here, no daemon: `solve JOB.json [-o OUT] [--format json|csv|sto|opensim]`",
     lo_cmd_solve},
    {"submit", "send a job to the daemon: `submit JOB.json`, `submit --reference`", lo_cmd_submit},
    {"status", "show a job's state and progress: `status JOB`", lo_cmd_status},
    {"wait", "follow a job until it finishes (progress bar): `wait JOB`", lo_cmd_wait},
    {"results", "download a result: `results JOB [--format csv|sto|opensim] [-o FILE]`", lo_cmd_results},
    {"cancel", "dismiss a queued or running job: `cancel JOB`", lo_cmd_cancel},
    {"list", "list the daemon's jobs: `list [--status S]`", lo_cmd_list},
    {"campaign", "a Monte Carlo campaign of perturbed landings, solved here: `campaign --samples N --seed S`",
     lo_cmd_campaign},
    {"summary", "a finished job's comparison table (peak ACL force...): `summary JOB` or `summary FILE...`", lo_cmd_summary},
};
static const int ncommands = (int)(sizeof commands / sizeof commands[0]);

static void usage(FILE *out)
{
    fprintf(out, "landopt %s: optimal control of jump landings that minimise ACL force\n\n"
                 "usage: landopt COMMAND [ARGS]   (landopt COMMAND --help for its options)\n\n",
            lo_version());
    for (int i = 0; i < ncommands; i++) fprintf(out, "  %-8s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "\nexit codes: 0 success, 1 failed or not converged, 2 usage, 3 invalid input,\n"
                 "            4 cancelled, 5 daemon unreachable, 6 auth refused, 7 internal error\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return LO_EXIT_USAGE;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return LO_EXIT_OK;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("landopt %s\n", lo_version());
        return LO_EXIT_OK;
    }
    if (!strcmp(argv[1], "submit")) /* `submit --campaign ...`: cmd_campaign.c */
        for (int i = 2; i < argc; i++)
            if (!strcmp(argv[i], "--campaign")) return lo_cmd_campaign_submit(argc - 1, argv + 1);
    for (int i = 0; i < ncommands; i++)
        if (!strcmp(argv[1], commands[i].name)) return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "landopt: unknown command '%s' (landopt --help lists them)\n", argv[1]);
    return LO_EXIT_USAGE;
}
