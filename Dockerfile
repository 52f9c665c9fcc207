# syntax=docker/dockerfile:1
# msnav container image: build and test in one stage, ship only the program, its
# runtime libraries, the worlds, the experiments and the analysis in the other.
#
#   docker build -t msnav .
#   docker run --rm --user "$(id -u):$(id -g)" -v "$PWD/results:/data" \
#     msnav run /opt/msnav/experiments/smoke.yaml --out /data/smoke.h5
#
# Built at the default instruction-set level (MSNAV_ARCH=x86-64-v3, as a native
# default build, so both give the same numbers; docs/numerics.md). For a node without
# AVX2: --build-arg MSNAV_ARCH=portable (other numbers).
# For Apptainer/Singularity and Slurm see docs/cluster.md.

ARG DEBIAN_IMAGE=debian:bookworm-slim

# --- build: scripts/setup's package list, a Release build, the test suite -------
FROM ${DEBIAN_IMAGE} AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# scripts/setup is the single list of build and test packages; copied alone
# first so that this layer is cached while the sources change.
COPY scripts/setup scripts/setup
RUN bash scripts/setup && rm -rf /var/lib/apt/lists/*
COPY . .
# .git is not in the build context: pass the commit, e.g. --build-arg MSNAV_GIT_COMMIT=$(git rev-parse --short=12 HEAD)
ARG MSNAV_GIT_COMMIT=unknown
ARG MSNAV_ARCH=x86-64-v3
# Every test except the Slurm one (it starts a Slurm cluster: not in a build).
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DMSNAV_ARCH="${MSNAV_ARCH}" \
        -DMSNAV_BUILD_TESTS=ON -DMSNAV_BUILD_BENCHMARKS=OFF -DMSNAV_GIT_COMMIT="${MSNAV_GIT_COMMIT}" \
 && cmake --build /build -j "$(nproc)" \
 && cd /build \
 && ctest --output-on-failure -LE slurm -j "$(nproc)"

# --- runtime: the non -dev packages of the libraries msnav links, and the -------
# --- analysis' Python packages (Debian's python3) -------------------------------
FROM ${DEBIAN_IMAGE}
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
        libode8 libtbb12 libhdf5-103-1 libyaml-cpp0.7 \
        python3 python3-scipy python3-statsmodels python3-h5py python3-matplotlib \
        python3-pandas python3-yaml \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/msnav /usr/local/bin/msnav
COPY --from=build /src/worlds /opt/msnav/worlds
COPY --from=build /src/experiments /opt/msnav/experiments
COPY --from=build /src/scripts/analyze.py /src/scripts/compare_results.py /opt/msnav/scripts/
# The msnav package that scripts/analyze.py runs (it looks in ../python beside itself).
COPY --from=build /src/python /opt/msnav/python
# Fail the build if a shared library is missing or the Python stack is broken.
RUN ! ldd /usr/local/bin/msnav | grep 'not found' \
 && msnav --version \
 && python3 -c 'import h5py, matplotlib, numpy, pandas, scipy, statsmodels, yaml' \
 && python3 /opt/msnav/scripts/analyze.py --help >/dev/null \
 && useradd --create-home --uid 10001 --user-group --shell /usr/sbin/nologin msnav \
 && mkdir -p /data \
 && chown msnav:msnav /data
# Cluster file systems often lack the locks HDF5 uses by default; matplotlib
# needs a writable config dir whatever --user the container runs as.
ENV HDF5_USE_FILE_LOCKING=FALSE \
    MPLBACKEND=Agg \
    MPLCONFIGDIR=/tmp/matplotlib
USER msnav
WORKDIR /data
ENTRYPOINT ["msnav"]
CMD ["--help"]
