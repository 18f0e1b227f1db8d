#include "cli/app.h"

int main(int argc, char** argv) { return relight::cli::main(argc, argv); }
