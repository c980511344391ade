# Specimens (SPEC §2): pack -> bond, for the impact sphere and the tensile bar.
# Each rule depends on its executable, the stamp of the parameters it reads and its input artifacts.
# Under $(SPECIMENS), the scale's folder: shared by every VARIANT (the Makefile), read without it.

PACK_PARAMS := params/particles.toml params/packing.toml
BOND_PARAMS := params/particles.toml params/beams.toml params/bonding.toml

$(sort $(DATA) $(SPECIMENS)):
	@mkdir -p $@

$(SPECIMEN_STAMPS)/pack_%.toml: $(BIN)/fragsim-params FORCE
	$(call specimen_param_stamp,--stage pack --specimen $*,$(PACK_PARAMS))
$(SPECIMEN_STAMPS)/bond_%.toml: $(BIN)/fragsim-params FORCE
	$(call specimen_param_stamp,--stage bond --specimen $*,$(BOND_PARAMS))

$(SPECIMENS)/agglomerate_%.h5: $(BIN)/fragsim-pack $(SPECIMEN_STAMPS)/pack_%.toml | $(SPECIMENS)
	$(RUN) $(BIN)/fragsim-pack $(addprefix --params ,$(PACK_PARAMS)) $(SPECIMEN_FLAGS) --specimen $* -o $@

$(SPECIMENS)/specimen_%.h5: $(SPECIMENS)/agglomerate_%.h5 $(BIN)/fragsim-bond $(SPECIMEN_STAMPS)/bond_%.toml
	$(RUN) $(BIN)/fragsim-bond $(addprefix --params ,$(BOND_PARAMS)) $(SPECIMEN_FLAGS) --specimen $* --in $< -o $@

specimens: $(SPECIMENS)/specimen_sphere.h5 $(SPECIMENS)/specimen_bar.h5

# The files only pattern rules make, named here so that make never takes them as intermediate (it
# would delete them after use, and rebuild their consumers when one is missing). A blanket
# `.SECONDARY:` made every target intermediate instead, and GNU make 4.3 then remade an existing
# calibration.h5, and every impact after it, when one impact below `fit` was missing.
.PHONY: specimen-intermediates
specimen-intermediates: $(foreach s,sphere bar,$(SPECIMENS)/agglomerate_$(s).h5 \
  $(SPECIMEN_STAMPS)/pack_$(s).toml $(SPECIMEN_STAMPS)/bond_$(s).toml)
