// Prints lfdemd's OpenAPI document (openapi_document) to stdout, for the `lint` test.
#include <iostream>

#include "lfdem/server/routes.hpp"

int main() {
  std::cout << lfdem::server::openapi_document("0.0.0-lint") << "\n";
  return 0;
}
