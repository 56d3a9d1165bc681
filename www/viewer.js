// A small WebGL2 point-cloud viewer: one position buffer, one color buffer per
// viewport (side by side shares the camera), orbit / pan / zoom with the mouse,
// drawn on demand. Points with NaN coordinates are left out once, on load.

import { validPoints } from './lib/index.js';

const VERTEX = `#version 300 es
in vec3 position;
in vec3 color;
uniform mat4 viewProjection;
uniform float pointSize;
out vec3 vColor;
void main() {
  gl_Position = viewProjection * vec4(position, 1.0);
  gl_PointSize = pointSize;
  vColor = color;
}`;
const FRAGMENT = `#version 300 es
precision mediump float;
in vec3 vColor;
out vec4 outColor;
void main() { outColor = vec4(vColor, 1.0); }`;

function compile(gl, type, source) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(shader));
  return shader;
}

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => { const l = Math.hypot(...a) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

function lookAt(eye, target, up) {
  const z = norm(sub(eye, target));
  const x = norm(cross(up, z));
  const y = cross(z, x);
  return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, -dot(x, eye), -dot(y, eye), -dot(z, eye), 1];
}

function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2);
  return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / (near - far), -1, 0, 0, (2 * far * near) / (near - far), 0];
}

function multiply(a, b) {
  const out = new Array(16).fill(0);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) for (let k = 0; k < 4; k++) out[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return out;
}

export class Viewer {
  constructor(canvas) {
    this.canvas = canvas;
    const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: true });
    if (!gl) throw new Error('This browser has no WebGL2: the 3D view is unavailable (the image view still works).');
    this.gl = gl;
    const program = gl.createProgram();
    gl.attachShader(program, compile(gl, gl.VERTEX_SHADER, VERTEX));
    gl.attachShader(program, compile(gl, gl.FRAGMENT_SHADER, FRAGMENT));
    gl.linkProgram(program);
    this.program = program;
    this.uniforms = { viewProjection: gl.getUniformLocation(program, 'viewProjection'), pointSize: gl.getUniformLocation(program, 'pointSize') };
    this.positionBuffer = gl.createBuffer();
    this.colorBuffers = [gl.createBuffer(), gl.createBuffer()];
    this.vaos = [gl.createVertexArray(), gl.createVertexArray()];
    this.count = 0;
    this.viewports = 1;
    this.pointSize = 2;
    this.valid = null;
    this.camera = { yaw: 0, pitch: 0, distance: 3, target: [0, 0, 2], pan: [0, 0, 0] };
    this._bindMouse();
    new ResizeObserver(() => this.draw()).observe(canvas);
  }

  /** New cloud: keep the valid points' positions, frame the camera on them. */
  setCloud(positions) {
    const n = positions.length / 3;
    // Typed arrays throughout: a 10-million-point scan is no array of numbers.
    let valid = new Uint32Array(n);
    let count = 0;
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    const isValid = validPoints(positions);
    for (let i = 0; i < n; i++) {
      const x = positions[3 * i], y = positions[3 * i + 1], z = positions[3 * i + 2];
      if (isValid[i]) {
        valid[count++] = i;
        if (x < lo[0]) lo[0] = x; if (x > hi[0]) hi[0] = x;
        if (y < lo[1]) lo[1] = y; if (y > hi[1]) hi[1] = y;
        if (z < lo[2]) lo[2] = z; if (z > hi[2]) hi[2] = z;
      }
    }
    valid = valid.slice(0, count);
    this.valid = valid;
    const packed = count === n ? positions : new Float32Array(3 * count);
    if (packed !== positions) {
      for (let k = 0; k < count; k++) packed.set(positions.subarray(3 * valid[k], 3 * valid[k] + 3), 3 * k);
    }
    const gl = this.gl;
    gl.bindBuffer(gl.ARRAY_BUFFER, this.positionBuffer);
    gl.bufferData(gl.ARRAY_BUFFER, packed, gl.STATIC_DRAW);
    this.count = count;
    if (count) {
      this.home = { center: [0, 1, 2].map((a) => (lo[a] + hi[a]) / 2), size: Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) || 1 };
    }
    this.resetCamera();
  }

  resetCamera() {
    if (!this.home) return;
    this.camera = { yaw: 0, pitch: 0, distance: this.home.size * 1.1, target: [...this.home.center], pan: [0, 0, 0] };
    this.draw();
  }

  /** Colors (Uint8 rgb per point of the whole cloud) of viewport k. */
  setColors(k, colors) {
    const gl = this.gl;
    const valid = this.valid;
    let packed = colors;
    if (valid.length !== colors.length / 3) {
      packed = new Uint8Array(3 * this.count);
      for (let j = 0; j < valid.length; j++) {
        const i = 3 * valid[j];
        packed[3 * j] = colors[i];
        packed[3 * j + 1] = colors[i + 1];
        packed[3 * j + 2] = colors[i + 2];
      }
    }
    gl.bindVertexArray(this.vaos[k]);
    const position = gl.getAttribLocation(this.program, 'position');
    gl.bindBuffer(gl.ARRAY_BUFFER, this.positionBuffer);
    gl.enableVertexAttribArray(position);
    gl.vertexAttribPointer(position, 3, gl.FLOAT, false, 0, 0);
    const color = gl.getAttribLocation(this.program, 'color');
    gl.bindBuffer(gl.ARRAY_BUFFER, this.colorBuffers[k]);
    gl.bufferData(gl.ARRAY_BUFFER, packed, gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(color);
    gl.vertexAttribPointer(color, 3, gl.UNSIGNED_BYTE, true, 0, 0);
    gl.bindVertexArray(null);
    this.draw();
  }

  setViewports(n) {
    this.viewports = n;
    this.draw();
  }

  setPointSize(size) {
    this.pointSize = size;
    this.draw();
  }

  draw() {
    if (this._pending) return;
    this._pending = requestAnimationFrame(() => {
      this._pending = 0;
      this._render();
    });
  }

  _render() {
    const { gl, canvas } = this;
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
    gl.clearColor(0.082, 0.086, 0.102, 1);
    gl.disable(gl.SCISSOR_TEST);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!this.count) return;
    gl.enable(gl.DEPTH_TEST);
    gl.useProgram(this.program);
    const c = this.camera;
    const target = [c.target[0] + c.pan[0], c.target[1] + c.pan[1], c.target[2] + c.pan[2]];
    // Camera frame of the data: x right, y down, z forward; yaw about −y, pitch about x.
    const eye = [
      target[0] - c.distance * Math.sin(c.yaw) * Math.cos(c.pitch),
      target[1] - c.distance * Math.sin(c.pitch),
      target[2] - c.distance * Math.cos(c.yaw) * Math.cos(c.pitch),
    ];
    const vw = Math.floor(w / this.viewports);
    const view = lookAt(eye, target, [0, -1, 0]);
    const projection = perspective((50 * Math.PI) / 180, vw / h, c.distance / 1000, c.distance * 100);
    gl.uniformMatrix4fv(this.uniforms.viewProjection, false, multiply(projection, view));
    gl.uniform1f(this.uniforms.pointSize, this.pointSize * dpr);
    for (let k = 0; k < this.viewports; k++) {
      gl.viewport(k * vw, 0, vw, h);
      gl.enable(gl.SCISSOR_TEST);
      gl.scissor(k * vw, 0, vw, h);
      gl.bindVertexArray(this.vaos[k]);
      gl.drawArrays(gl.POINTS, 0, this.count);
    }
    gl.bindVertexArray(null);
  }

  _bindMouse() {
    const canvas = this.canvas;
    let last = null;
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
    canvas.addEventListener('pointerdown', (e) => {
      last = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener('pointerup', () => (last = null));
    canvas.addEventListener('pointermove', (e) => {
      if (!last) return;
      const dx = e.clientX - last.x;
      const dy = e.clientY - last.y;
      last.x = e.clientX;
      last.y = e.clientY;
      const c = this.camera;
      if (last.pan) {
        const s = (c.distance / canvas.clientHeight) * 0.9;
        const right = [Math.cos(c.yaw), 0, -Math.sin(c.yaw)];
        c.pan[0] -= dx * s * right[0];
        c.pan[2] -= dx * s * right[2];
        c.pan[1] -= dy * s;
      } else {
        c.yaw -= dx * 0.005;
        c.pitch = Math.max(-1.5, Math.min(1.5, c.pitch - dy * 0.005));
      }
      this.draw();
    });
    canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.camera.distance *= Math.exp(e.deltaY * 0.001);
      this.draw();
    }, { passive: false });
  }
}
