vitruvian_module(core)
