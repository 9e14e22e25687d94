// The surface's material: three's Lambert shading with the geomorph and the patch colours
// done on the GPU. Each vertex has its start (position0, normal0) and end (position,
// normal); one uniform, `morph`, goes from 0 to 1, so a morph costs the main thread no
// per-vertex work. The colour of a vertex is its patch's, read from a small texture
// (one texel a patch), so recolouring writes one value a patch, not one a vertex.
import { DataTexture, DoubleSide, FloatType, MeshLambertMaterial, RGBAFormat } from 'three';

const PALETTE_WIDTH = 256;

export class MorphMaterial extends MeshLambertMaterial {
  constructor(patchCount = 1) {
    super({ side: DoubleSide });
    this.morph = { value: 1 };
    this.palette = { value: paletteTexture(patchCount) };
    this.onBeforeCompile = (shader) => {
      shader.uniforms.morph = this.morph;
      shader.uniforms.palette = this.palette;
      shader.vertexShader = shader.vertexShader
        .replace('#include <common>', `#include <common>
attribute vec3 position0;
attribute vec3 normal0;
attribute float patchId;
uniform float morph;
uniform sampler2D palette;
varying vec3 vPatchColor;`)
        .replace('#include <beginnormal_vertex>', 'vec3 objectNormal = normalize(mix(normal0, normal, morph));')
        .replace('#include <begin_vertex>', 'vec3 transformed = mix(position0, position, morph);')
        .replace('#include <color_vertex>', `#include <color_vertex>
int p = int(patchId + 0.5);
vPatchColor = texelFetch(palette, ivec2(p % ${PALETTE_WIDTH}, p / ${PALETTE_WIDTH}), 0).rgb;`);
      shader.fragmentShader = shader.fragmentShader
        .replace('#include <common>', '#include <common>\nvarying vec3 vPatchColor;')
        .replace('#include <color_fragment>', '#include <color_fragment>\ndiffuseColor.rgb *= vPatchColor;');
    };
  }

  customProgramCacheKey() { return 'patchwave-morph'; }

  // Patches' colours: f(p) -> [r, g, b] (linear), for every patch.
  setPatchColors(patchCount, colourOf) {
    let texture = this.palette.value;
    if (texture.userData.patches < patchCount) {
      texture.dispose();
      texture = this.palette.value = paletteTexture(patchCount);
    }
    const data = texture.image.data;
    for (let p = 0; p < patchCount; p++) data.set([...colourOf(p), 1], 4 * p);
    texture.needsUpdate = true;
  }

  dispose() {
    this.palette.value.dispose();
    super.dispose();
  }
}

function paletteTexture(patchCount) {
  const rows = Math.max(1, Math.ceil(patchCount / PALETTE_WIDTH));
  const texture = new DataTexture(new Float32Array(PALETTE_WIDTH * rows * 4).fill(1), PALETTE_WIDTH, rows, RGBAFormat, FloatType);
  texture.userData.patches = PALETTE_WIDTH * rows;
  texture.needsUpdate = true;
  return texture;
}
