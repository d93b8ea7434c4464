// slvs keys: every scenario key from the schema (scenario/scenario_fields.hpp), one per line
// ("camera.fx"), or with --markdown the key tables of docs/scenario.md.
#include <iostream>
#include <memory>

#include <slvs/scenario/scenario_fields.hpp>

#include "command_registry.hpp"

namespace slvs::cli {
namespace {

struct KeysCli {
  bool markdown = false;
};

void list(const std::string& path, const TableSpec& spec) {
  for (const FieldSpec& f : spec.fields) {
    const std::string key = path.empty() ? std::string(f.name) : path + "." + std::string(f.name);
    if (f.type == FieldType::kTables) {
      list(key + "[i]", *f.entry);
      continue;
    }
    std::cout << key << "\n";
  }
}

int run(const KeysCli& cli) {
  if (cli.markdown) {
    std::cout << scenario_keys_markdown() << std::flush;
    return 0;
  }
  for (const TableSpec& section : scenario_schema()) list(std::string(section.path), section);
  std::cout << std::flush;
  return 0;
}

const Command<KeysCli> kKeys(
    "keys", "List every scenario key (one per line), or print the key tables of docs/scenario.md",
    [](CLI::App* sub, KeysCli* cli) {
      sub->add_flag("--markdown", cli->markdown,
                    "Print the key tables of docs/scenario.md (Markdown) instead");
    },
    [](KeysCli* cli) { return run(*cli); });

}  // namespace
}  // namespace slvs::cli
