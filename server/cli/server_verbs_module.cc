// librio10_server_verbs.so: the service's verbs (serve, worker, admin, submit, demo): HTTP,
// SQLite, libsodium, and for the demo every offline step.
#define RIO10_IN_server(name, function) {name, function},
#include "server/cli/verb_module_entry.inc"
