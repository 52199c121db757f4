// millkin-server: the job service over the engine's process registry.
#include "processes.hpp"
#include "server/server.hpp"

int main(int argc, char** argv) { return millkin::server::server_main(argc, argv, millkin::processes()); }
