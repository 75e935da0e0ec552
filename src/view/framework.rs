//! egui plumbing over `pixels`: window events in, one egui pass per frame,
//! tessellation, and the wgpu pass that draws the UI (with the traced image
//! as a native texture) onto the window surface or an offscreen capture.

use egui::{ClippedPrimitive, TextureId, TexturesDelta};
use egui_wgpu::{Renderer, RendererOptions, ScreenDescriptor};
use pixels::{wgpu, Pixels, PixelsContext};
use winit::event::WindowEvent;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// egui context, input state and renderer; knows nothing of the scene.
pub struct Framework {
    ctx: egui::Context,
    state: egui_winit::State,
    renderer: Renderer,
    screen: ScreenDescriptor,
    paint_jobs: Vec<ClippedPrimitive>,
    textures: TexturesDelta,
    render_texture: TextureId,
}

impl Framework {
    /// Sets egui up for `window`, drawing with the device and surface
    /// format of `pixels`, whose pixel buffer becomes texture
    /// [`Framework::render_texture`].
    pub fn new(event_loop: &ActiveEventLoop, window: &Window, pixels: &Pixels) -> Self {
        let ctx = egui::Context::default();
        // Dark whatever the desktop's theme: the render reads best beside it.
        ctx.set_theme(egui::ThemePreference::Dark);
        let max_side = pixels.device().limits().max_texture_dimension_2d as usize;
        let scale = window.scale_factor() as f32;
        let state =
            egui_winit::State::new(ctx.clone(), ctx.viewport_id(), event_loop, Some(scale), None, Some(max_side));
        let mut renderer = Renderer::new(pixels.device(), pixels.render_texture_format(), RendererOptions::default());
        let view = pixels.texture().create_view(&wgpu::TextureViewDescriptor::default());
        let render_texture = renderer.register_native_texture(pixels.device(), &view, wgpu::FilterMode::Linear);
        let size = window.inner_size();
        let screen =
            ScreenDescriptor { size_in_pixels: [size.width.max(1), size.height.max(1)], pixels_per_point: scale };
        Framework {
            ctx,
            state,
            renderer,
            screen,
            paint_jobs: Vec::new(),
            textures: TexturesDelta::default(),
            render_texture,
        }
    }

    /// The egui texture showing the pixel buffer of `pixels`.
    pub fn render_texture(&self) -> TextureId {
        self.render_texture
    }

    /// Feeds a window event to egui; true when egui consumed it.
    pub fn on_window_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        self.state.on_window_event(window, event).consumed
    }

    /// Follows a surface resize (physical pixels; zero sizes are ignored).
    pub fn resize(&mut self, width: u32, height: u32) {
        if width > 0 && height > 0 {
            self.screen.size_in_pixels = [width, height];
        }
    }

    /// Follows a change of the window's DPI scale factor.
    pub fn set_scale_factor(&mut self, scale: f64) {
        self.screen.pixels_per_point = scale as f32;
    }

    /// Size of the surface in physical pixels.
    pub fn size_in_pixels(&self) -> [u32; 2] {
        self.screen.size_in_pixels
    }

    /// Physical pixels per egui point.
    pub fn pixels_per_point(&self) -> f32 {
        self.screen.pixels_per_point
    }

    /// Runs one egui pass with `ui` and tessellates its output.
    pub fn run(&mut self, window: &Window, ui: impl FnMut(&mut egui::Ui)) {
        let input = self.state.take_egui_input(window);
        let output = self.ctx.run_ui(input, ui);
        self.state.handle_platform_output(window, output.platform_output);
        self.textures.append(output.textures_delta);
        self.screen.pixels_per_point = output.pixels_per_point;
        self.paint_jobs = self.ctx.tessellate(output.shapes, output.pixels_per_point);
    }

    /// Points the render texture at the (possibly recreated) pixel buffer
    /// texture of `pixels`; call after `Pixels::resize_buffer`.
    pub fn refresh_render_texture(&mut self, pixels: &Pixels) {
        let view = pixels.texture().create_view(&wgpu::TextureViewDescriptor::default());
        self.renderer.update_egui_texture_from_wgpu_texture(
            pixels.device(),
            &view,
            wgpu::FilterMode::Linear,
            self.render_texture,
        );
    }

    /// Uploads this frame's textures and buffers, then draws the UI into
    /// `target` and, when given, into `extra` (an offscreen capture of the
    /// same size and format).
    pub fn render(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        extra: Option<&wgpu::TextureView>,
        context: &PixelsContext,
    ) {
        for (id, delta) in &self.textures.set {
            self.renderer.update_texture(&context.device, &context.queue, *id, delta);
        }
        let user_buffers =
            self.renderer.update_buffers(&context.device, &context.queue, encoder, &self.paint_jobs, &self.screen);
        if !user_buffers.is_empty() {
            context.queue.submit(user_buffers);
        }
        for view in std::iter::once(target).chain(extra) {
            self.draw(encoder, view);
        }
        for id in std::mem::take(&mut self.textures.free) {
            self.renderer.free_texture(&id);
        }
        self.textures.set.clear();
    }

    fn draw(&self, encoder: &mut wgpu::CommandEncoder, view: &wgpu::TextureView) {
        let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("kinema_egui"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::BLACK), store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let mut pass = pass.forget_lifetime();
        self.renderer.render(&mut pass, &self.paint_jobs, &self.screen);
    }
}
