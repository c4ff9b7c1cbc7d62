# `make deps`: install the Debian packages the project needs, only those missing.
# As root it runs apt-get; otherwise it prints the one command to run.
DEB_PACKAGES := build-essential g++ make pkg-config \
  liblcm-dev liblcm-bin libmujoco-dev libmujoco-samples libfftw3-dev libcmocka-dev \
  libeigen3-dev gcc-arm-none-eabi libnewlib-arm-none-eabi python3-matplotlib python3-numpy \
  cppcheck valgrind libinih-dev libosmesa6-dev libgl1-mesa-dri \
  iproute2 util-linux qemu-system-arm clang libclang-rt-14-dev \
  liblcm-java libjchart2d-java openjdk-17-jdk-headless ffmpeg libglfw3-dev xvfb xauth \
  python3-distributed python3-tqdm libmsgpack-dev python3-msgpack python3-optuna

DEPS_STAMP := $(BUILD)/.deps-ok

.PHONY: deps
deps: $(DEPS_STAMP) ## install the missing Debian packages (as root; otherwise prints the command)

$(DEPS_STAMP): mk/deps.mk
	$(Q)sh mk/deps.sh $(DEB_PACKAGES)
	$(Q)mkdir -p $(@D) && touch $@
