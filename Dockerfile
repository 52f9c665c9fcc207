# syntax=docker/dockerfile:1
# msnav container images: one build stage, two images to ship.
#   runtime   msnav, its shared libraries, the worlds and the experiments (no Python)
#   analysis  runtime plus Debian's python3 with the analysis (scripts/analyze.py)
# Without --target the last stage, analysis, is built.
#
#   docker build --target runtime -t msnav:runtime .
#   docker build --target analysis -t msnav .
#   docker run --rm --user "$(id -u):$(id -g)" -v "$PWD/results:/data" \
#     msnav run /opt/msnav/experiments/smoke.yaml --out /data/smoke.h5
#
# Podman builds it the same way; on a machine without a registry, pass a local
# Debian base, e.g. --build-arg DEBIAN_IMAGE=localhost/msnav-base:bookworm
# (scripts/container-test makes one with mmdebstrap; docs/cluster.md).
# Built at the default instruction-set level (MSNAV_ARCH=x86-64-v3, as a native
# default build, so both give the same numbers; docs/numerics.md). For a node without
# AVX2: --build-arg MSNAV_ARCH=portable (other numbers).
# For Apptainer/Singularity and Slurm see docs/cluster.md.

ARG DEBIAN_IMAGE=debian:bookworm-slim

# --- build: scripts/setup's package list, a Release build, the tests ------------
FROM ${DEBIAN_IMAGE} AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# Which tests the build runs; a failing test fails the build.
#   full   every test except the Slurm one (it starts a Slurm cluster: not in a build)
#   quick  only the model-equation tests, compiled alone and run in seconds
#          (what scripts/container-test runs in CI, after scripts/test)
#   none   no tests, and none is compiled
ARG MSNAV_TESTS=full
# scripts/setup is the single list of build and test packages; copied alone
# first so that this layer is cached while the sources change. Only the full
# tests need the Python stack (the analysis tests); quick and none compile C++ only.
COPY scripts/setup scripts/setup
RUN bash scripts/setup "$([ "${MSNAV_TESTS}" = full ] && echo build || echo compile)" \
 && apt-get clean && rm -rf /var/lib/apt/lists/*
COPY . .
# .git is not in the build context: pass the commit, e.g. --build-arg MSNAV_GIT_COMMIT=$(git rev-parse --short=12 HEAD)
ARG MSNAV_GIT_COMMIT=unknown
ARG MSNAV_ARCH=x86-64-v3
RUN case "${MSNAV_TESTS}" in \
      full)  tests=ON;  targets="all" ;; \
      quick) tests=ON;  targets="msnav msnav_model_equation_tests" ;; \
      none)  tests=OFF; targets="msnav" ;; \
      *) echo "MSNAV_TESTS must be full, quick or none, not '${MSNAV_TESTS}'" >&2; exit 2 ;; \
    esac \
 && cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DMSNAV_ARCH="${MSNAV_ARCH}" \
        -DMSNAV_BUILD_TESTS="${tests}" -DMSNAV_BUILD_BENCHMARKS=OFF -DMSNAV_GIT_COMMIT="${MSNAV_GIT_COMMIT}" \
 && cmake --build /build -j "$(nproc)" --target ${targets} \
 && cd /build \
 && case "${MSNAV_TESTS}" in \
      full)  ctest --output-on-failure -LE slurm -j "$(nproc)" ;; \
      quick) tests/msnav_model_equation_tests --gtest_brief=1 ;; \
    esac

# --- runtime: msnav and the non -dev packages of the libraries it links ---------
FROM ${DEBIAN_IMAGE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends libode8 libtbb12 libhdf5-103-1 libyaml-cpp0.7 \
 && apt-get clean \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/msnav /usr/local/bin/msnav
COPY --from=build /src/worlds /opt/msnav/worlds
COPY --from=build /src/experiments /opt/msnav/experiments
# Fail the build if a shared library is missing.
RUN ! ldd /usr/local/bin/msnav | grep 'not found' \
 && msnav --version \
 && useradd --create-home --uid 10001 --user-group --shell /usr/sbin/nologin msnav \
 && mkdir -p /data \
 && chown msnav:msnav /data
# Cluster file systems often lack the locks HDF5 uses by default.
ENV HDF5_USE_FILE_LOCKING=FALSE
USER msnav
WORKDIR /data
ENTRYPOINT ["msnav"]
CMD ["--help"]

# --- analysis: runtime plus Debian's python3 and the analysis' packages ---------
FROM runtime AS analysis
USER root
# python3-scipy Depends (not Recommends) on python3-pythran, which Depends on g++,
# Boost's headers and python3-dev: they come with scipy in bookworm. Of pythran's
# BLAS alternatives (libopenblas-dev | libatlas-base-dev | libblas-dev) the
# reference libblas-dev is named here, the smallest.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
        python3 python3-scipy python3-statsmodels python3-h5py python3-matplotlib \
        python3-pandas python3-yaml libblas-dev \
 && apt-get clean \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/scripts/analyze.py /src/scripts/compare_results.py /opt/msnav/scripts/
# The msnav package that scripts/analyze.py runs (it looks in ../python beside itself).
COPY --from=build /src/python /opt/msnav/python
# Fail the build if the Python stack is broken.
RUN python3 -c 'import h5py, matplotlib, numpy, pandas, scipy, statsmodels, yaml' \
 && python3 /opt/msnav/scripts/analyze.py --help >/dev/null
# matplotlib needs a writable config dir whatever --user the container runs as.
ENV MPLBACKEND=Agg \
    MPLCONFIGDIR=/tmp/matplotlib
USER msnav
