# Build of the foamfit OpenFOAM plugin with plain g++ (what wmake would run for
# Debian's OpenFOAM v1912: label size 32, double precision, Gcc, Opt).
#
# Normally driven by scripts/build-plugin.sh, which passes
#   OF_SRC  the unpacked v1912 source with lnInclude dirs (scripts/install-openfoam.sh)
#   OUT     the build folder (build/of-plugin)
# Incremental: objects depend on their sources, headers (-MMD) and this Makefile.

OF_SRC ?= ../build/openfoam-src/OpenFOAM-v1912
OUT    ?= ../build/of-plugin
OF_LIB ?= /usr/lib

CXX      := g++
STD      := -std=c++11
ARCH     := -m64 -pthread
GFLAGS   := -DOPENFOAM=1912 -DWM_DP -DWM_LABEL_SIZE=32
PTFLAGS  := -DNoRepository -ftemplate-depth-100
OPT      := -O3
WARN     := -Wall -Wextra -Wold-style-cast -Wnon-virtual-dtor \
            -Wno-unused-parameter -Wno-invalid-offsetof -Wno-attributes \
            -Wno-unknown-pragmas

PLUGIN_INC := -Icore -IfunctionObjects/fiberOrientation \
              -IfunctionObjects/thermosetEnergy \
              -IfvOptions/anisotropicViscosity \
              -IviscosityModels/castroMacosko
OF_INC     := -I$(OF_SRC)/src/finiteVolume/lnInclude \
              -I$(OF_SRC)/src/meshTools/lnInclude \
              -I$(OF_SRC)/src/transportModels/incompressible/lnInclude \
              -I$(OF_SRC)/src/OpenFOAM/lnInclude \
              -I$(OF_SRC)/src/OSspecific/POSIX/lnInclude

CXXFLAGS := $(STD) $(ARCH) $(GFLAGS) $(WARN) $(OPT) $(PTFLAGS) \
            $(PLUGIN_INC) $(OF_INC) -fPIC

LINKFLAGS := -Xlinker --add-needed -Xlinker --no-as-needed

LIB_SRCS := \
    core/fiberEigen.C \
    core/IBOF5.C \
    core/fiberOrientationModel.C \
    core/fiberStress.C \
    core/matrixImplicitFactor.C \
    functionObjects/fiberOrientation/fiberOrientation.C \
    functionObjects/thermosetEnergy/thermosetEnergy.C \
    fvOptions/anisotropicViscosity/anisotropicViscosity.C \
    viscosityModels/castroMacosko/castroMacosko.C

EXE_SRCS := utilities/foamfitFiberRates/foamfitFiberRates.C

LIB_OBJS := $(LIB_SRCS:%.C=$(OUT)/obj/%.o)
EXE_OBJS := $(EXE_SRCS:%.C=$(OUT)/obj/%.o)

LIB := $(OUT)/lib/libfoamfitFiber.so
EXE := $(OUT)/bin/foamfitFiberRates

OF_LIBS := -L$(OF_LIB) -lfiniteVolume -lmeshTools -lincompressibleTransportModels \
           -lOpenFOAM -ldl -lm

.PHONY: all clean
all: $(LIB) $(EXE)

$(OUT)/obj/%.o: %.C Makefile
	@mkdir -p $(dir $@)
	@echo "    g++ $<"
	@$(CXX) $(CXXFLAGS) -MMD -MP -c $< -o $@

$(LIB): $(LIB_OBJS)
	@mkdir -p $(dir $@)
	@echo "    link $@"
	@$(CXX) $(CXXFLAGS) -shared $(LINKFLAGS) $(LIB_OBJS) $(OF_LIBS) -o $@

$(EXE): $(EXE_OBJS) $(LIB)
	@mkdir -p $(dir $@)
	@echo "    link $@"
	@$(CXX) $(CXXFLAGS) $(LINKFLAGS) $(EXE_OBJS) \
	    -L$(OUT)/lib -lfoamfitFiber $(OF_LIBS) \
	    -Wl,-rpath,'$$ORIGIN/../lib' -o $@

clean:
	rm -rf $(OUT)/obj $(OUT)/lib $(OUT)/bin

-include $(LIB_OBJS:.o=.d) $(EXE_OBJS:.o=.d)
