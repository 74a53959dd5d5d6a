# The lab's service (REST API on 8000, viser 3D viewer on 8080), data in the /data volume.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    IJL_DATA_DIR=/data \
    NUMBA_CACHE_DIR=/home/lab/.cache/numba

RUN useradd --create-home --uid 1000 lab \
    && mkdir -p /data /home/lab/.cache/numba \
    && chown -R lab:lab /data /home/lab/.cache

WORKDIR /srv/lab
# Dependencies first, so that a code change does not reinstall them; the service then runs
# from this directory's sources (python -m app finds app/, sim/ and static/ here).
COPY pyproject.toml README.md requirements.lock ./
COPY sim/__init__.py sim/__init__.py
COPY app/__init__.py app/__init__.py
RUN pip install -c requirements.lock . && pip uninstall -y insect-joint-lab
COPY sim sim
COPY app app
COPY static static

USER lab
VOLUME /data
EXPOSE 8000 8080
# Inside a container the service must listen on all of its interfaces for -p to reach it;
# publish the ports on the host's loopback only (see README) unless you mean to share them.
CMD ["python", "-m", "app", "--host", "0.0.0.0", "--port", "8000", "--viewer-port", "8080", "--data-dir", "/data"]
