FROM python:3.11-slim

RUN useradd --create-home --uid 1000 lab \
    && mkdir -p /data \
    && chown lab:lab /data

WORKDIR /srv/lab
COPY . .
RUN pip install --no-cache-dir .

EXPOSE 8000 8080
VOLUME /data
USER lab
CMD ["python", "-m", "app", "--host", "0.0.0.0", "--port", "8000"]
