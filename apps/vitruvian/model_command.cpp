#include <iostream>
#include <memory>

#include "body/model.hpp"
#include "commands.hpp"
#include "io/atomic_file.hpp"

namespace vitruvian::app {

namespace {

struct ModelArgs {
  std::string from, out;
  double height_mm = 0.0;
};

int run_model(const ModelArgs& a) {
  body::BodyModel m = load_model_or_default(a.from);
  if (a.height_mm > 0) m = m.scaled_to_height(a.height_mm);
  if (a.out.empty()) {
    std::cout << m.to_toml();
  } else {
    io::write_text_file(a.out, m.to_toml());
    std::cout << "Wrote " << a.out << "\n";
  }
  return 0;
}

}  // namespace

void register_model(CLI::App& app, Action& action) {
  auto args = std::make_shared<ModelArgs>();
  auto* cmd = app.add_subcommand(
      "model", "Print or write a body model file (thesis 5.3.1), optionally scaled");
  cmd->add_option("--from", args->from, "Model TOML to start from (default: the generic adult)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--height", args->height_mm, "Scale to this standing height (mm)")
      ->check(CLI::Range(500.0, 2600.0));
  cmd->add_option("--out", args->out, "Write here instead of printing");
  cmd->callback([&action, args] { action = [args] { return run_model(*args); }; });
}

}  // namespace vitruvian::app
