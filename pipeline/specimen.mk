# Specimens (SPEC §2): pack -> bond, for the impact sphere and the tensile bar.
# Each rule depends on its executable, the stamp of the parameters it reads and its input artifacts.

PACK_PARAMS := params/particles.toml params/packing.toml
BOND_PARAMS := params/particles.toml params/beams.toml params/bonding.toml

$(DATA):
	@mkdir -p $@

$(STAMPS)/pack_%.toml: $(BIN)/fragsim-params FORCE
	$(call param_stamp,--stage pack --specimen $*,$(PACK_PARAMS))
$(STAMPS)/bond_%.toml: $(BIN)/fragsim-params FORCE
	$(call param_stamp,--stage bond --specimen $*,$(BOND_PARAMS))

$(DATA)/agglomerate_%.h5: $(BIN)/fragsim-pack $(STAMPS)/pack_%.toml | $(DATA)
	$(RUN) $(BIN)/fragsim-pack $(addprefix --params ,$(PACK_PARAMS)) $(STAGE_FLAGS) --specimen $* -o $@

$(DATA)/specimen_%.h5: $(DATA)/agglomerate_%.h5 $(BIN)/fragsim-bond $(STAMPS)/bond_%.toml
	$(RUN) $(BIN)/fragsim-bond $(addprefix --params ,$(BOND_PARAMS)) $(STAGE_FLAGS) --specimen $* --in $< -o $@

specimens: $(DATA)/specimen_sphere.h5 $(DATA)/specimen_bar.h5
