// Draws one scene on a WebGPU device as shadercheck's wgpu runner does:
// the same WGSL, vertex streams, uniform bytes and textures, an
// rgba32float (or r32float / rg32float) target over a depth32float buffer,
// read back with copyTextureToBuffer. Used by the tool through the
// DevTools protocol and by the report's webgpu.html, so both draw alike.
//
// `desc` is plain data: byte arrays are base64 strings.
window.shadercheckDraw = async (device, desc) => {
  const bytes = (b64) => Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
  const errors = [];
  for (const f of ["validation", "out-of-memory", "internal"]) device.pushErrorScope(f);
  const module = (code) => device.createShaderModule({ code });
  const vs = module(desc.wgsl[0]);
  const fs = module(desc.wgsl[1]);
  const formats = { 1: "r32float", 2: "rg32float", 4: "rgba32float" };
  const format = formats[desc.channels] || "rgba32float";
  const entries = [];
  const bindings = [];
  const stages = GPUShaderStage.VERTEX | GPUShaderStage.FRAGMENT;
  for (const u of desc.uniforms) {
    entries.push({ binding: u.binding, visibility: stages, buffer: { type: "uniform" } });
    const data = bytes(u.bytes);
    const buffer = device.createBuffer({
      size: Math.max(16, Math.ceil(data.length / 16) * 16),
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    device.queue.writeBuffer(buffer, 0, data);
    bindings.push({ binding: u.binding, resource: { buffer } });
  }
  for (const t of desc.textures) {
    const depth = t.shape === "depth";
    const view = {
      d2: "2d", d2array: "2d-array", cube: "cube", d3: "3d", cubearray: "cube-array", depth: "2d",
    }[t.shape];
    entries.push({
      binding: t.texture_binding,
      visibility: stages,
      texture: { sampleType: depth ? "depth" : "float", viewDimension: view },
    });
    entries.push({
      binding: t.sampler_binding,
      visibility: stages,
      sampler: { type: depth ? "comparison" : "filtering" },
    });
    const [texture, sampler] = depth ? depthTexture(device, t) : colorTexture(device, t, bytes);
    bindings.push({ binding: t.texture_binding, resource: texture.createView({ dimension: view }) });
    bindings.push({ binding: t.sampler_binding, resource: sampler });
  }
  const layout = device.createBindGroupLayout({ entries });
  const pipeline = device.createRenderPipeline({
    layout: device.createPipelineLayout({ bindGroupLayouts: [layout] }),
    vertex: {
      module: vs,
      entryPoint: desc.entry_points[0],
      buffers: desc.streams.map((s) => ({
        arrayStride: s.stride,
        attributes: [{ format: s.format, offset: 0, shaderLocation: s.location }],
      })),
    },
    fragment: { module: fs, entryPoint: desc.entry_points[1], targets: [{ format }] },
    primitive: { topology: desc.topology, cullMode: "none" },
    depthStencil: {
      format: "depth32float",
      depthWriteEnabled: desc.depth_test,
      depthCompare: desc.depth_test ? "less" : "always",
    },
  });
  const size = [desc.width, desc.height];
  const usage = GPUTextureUsage.RENDER_ATTACHMENT;
  const color = device.createTexture({ size, format, usage: usage | GPUTextureUsage.COPY_SRC });
  const depth = device.createTexture({ size, format: "depth32float", usage });
  const encoder = device.createCommandEncoder();
  const [r, g, b, a] = desc.clear;
  const pass = encoder.beginRenderPass({
    colorAttachments: [{ view: color.createView(), clearValue: { r, g, b, a }, loadOp: "clear", storeOp: "store" }],
    depthStencilAttachment: { view: depth.createView(), depthClearValue: 1, depthLoadOp: "clear", depthStoreOp: "store" },
  });
  pass.setPipeline(pipeline);
  if (entries.length) pass.setBindGroup(0, device.createBindGroup({ layout, entries: bindings }));
  desc.streams.forEach((s, i) => {
    const data = bytes(s.data);
    const buffer = device.createBuffer({
      size: Math.max(4, Math.ceil(data.length / 4) * 4),
      usage: GPUBufferUsage.VERTEX | GPUBufferUsage.COPY_DST,
    });
    device.queue.writeBuffer(buffer, 0, data);
    pass.setVertexBuffer(i, buffer);
  });
  if (desc.indices) {
    const data = bytes(desc.indices);
    const buffer = device.createBuffer({ size: Math.max(4, data.length), usage: GPUBufferUsage.INDEX | GPUBufferUsage.COPY_DST });
    device.queue.writeBuffer(buffer, 0, data);
    pass.setIndexBuffer(buffer, "uint32");
    pass.drawIndexed(data.length / 4);
  } else {
    pass.draw(desc.vertex_count);
  }
  pass.end();
  const texel = 4 * desc.channels;
  const row = Math.ceil((desc.width * texel) / 256) * 256;
  const readback = device.createBuffer({
    size: row * desc.height,
    usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
  });
  encoder.copyTextureToBuffer({ texture: color }, { buffer: readback, bytesPerRow: row }, size);
  device.queue.submit([encoder.finish()]);
  for (let i = 0; i < 3; i++) {
    const e = await device.popErrorScope();
    if (e) errors.push(e.message);
  }
  if (errors.length) return { error: errors.join("\n") };
  await readback.mapAsync(GPUMapMode.READ);
  const mapped = new Uint8Array(readback.getMappedRange());
  const pixels = new Uint8Array(desc.width * desc.height * texel);
  for (let y = 0; y < desc.height; y++) {
    pixels.set(mapped.subarray(y * row, y * row + desc.width * texel), y * desc.width * texel);
  }
  readback.unmap();
  return { pixels };
};

function colorTexture(device, t, bytes) {
  const layers = t.shape === "cube" || t.shape === "cubearray" ? 6 : 1;
  const texture = device.createTexture({
    size: [t.width, t.height, layers],
    dimension: t.shape === "d3" ? "3d" : "2d",
    format: "rgba8unorm",
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
  });
  const texels = bytes(t.texels);
  for (let layer = 0; layer < layers; layer++) {
    device.queue.writeTexture(
      { texture, origin: [0, 0, layer] },
      texels,
      { bytesPerRow: 4 * t.width, rowsPerImage: t.height },
      [t.width, t.height, 1],
    );
  }
  const sampler = device.createSampler({
    addressModeU: t.wrap,
    addressModeV: t.wrap,
    addressModeW: t.wrap,
    magFilter: t.filter,
    minFilter: t.filter,
    mipmapFilter: "nearest",
  });
  return [texture, sampler];
}

// A depth texture holding the probe's depth everywhere (depth formats
// take no copy, so a pass clears it) and a less-equal comparison sampler.
function depthTexture(device, t) {
  const texture = device.createTexture({
    size: [t.width, t.height],
    format: "depth32float",
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.RENDER_ATTACHMENT,
  });
  const encoder = device.createCommandEncoder();
  encoder.beginRenderPass({
    colorAttachments: [],
    depthStencilAttachment: { view: texture.createView(), depthClearValue: t.depth, depthLoadOp: "clear", depthStoreOp: "store" },
  }).end();
  device.queue.submit([encoder.finish()]);
  return [texture, device.createSampler({ compare: "less-equal" })];
}

// Bytes to base64, in slices (a spread of a whole frame overflows the stack).
window.shadercheckBase64 = (u8) => {
  let s = "";
  for (let i = 0; i < u8.length; i += 0x8000) {
    s += String.fromCharCode.apply(null, u8.subarray(i, i + 0x8000));
  }
  return btoa(s);
};
