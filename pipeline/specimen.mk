# Specimens (SPEC §2): pack -> bond, for the impact sphere and the tensile bar.
# Each rule depends on its executable, the parameter files it reads and its input artifacts.

PACK_PARAMS := params/particles.toml params/packing.toml
BOND_PARAMS := params/particles.toml params/beams.toml params/bonding.toml

$(DATA):
	@mkdir -p $@

$(DATA)/agglomerate_%.h5: $(BIN)/fragsim-pack $(PACK_PARAMS) $(SCALE_FILE) | $(DATA)
	$(RUN) $(BIN)/fragsim-pack $(addprefix --params ,$(PACK_PARAMS)) $(STAGE_FLAGS) --specimen $* -o $@

$(DATA)/specimen_%.h5: $(DATA)/agglomerate_%.h5 $(BIN)/fragsim-bond $(BOND_PARAMS) $(SCALE_FILE)
	$(RUN) $(BIN)/fragsim-bond $(addprefix --params ,$(BOND_PARAMS)) $(STAGE_FLAGS) --specimen $* --in $< -o $@

specimens: $(DATA)/specimen_sphere.h5 $(DATA)/specimen_bar.h5
